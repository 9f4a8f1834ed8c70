//! Runs one case: builds its scene at the chosen size and backends, steps it to its
//! end time or its first error (doing the case's injection on the way), and keeps what
//! the report and the expectations need.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use sluice_engine::{Simulation, StepError};

use super::inject::{Inject, Status};
use super::manifest::{Case, InjectedField, Injection, Particle, Size};
use super::measure::{Column, Sample, hydrostatic_errors, sample};
use super::outputs::{Writer, Written};
use crate::CliError;
use crate::cli::SceneArgs;
use crate::run::{assemble, load_setup};

/// Where an injection was done: what the diagnosis must name.
#[derive(Clone, Copy, Debug)]
pub struct Injected {
    pub step: u64,
    pub id: u32,
    pub field: InjectedField,
    /// Simulated time at the start of the step.
    pub time: f64,
}

/// A case's run, as the report and the expectations see it.
pub struct CaseRun {
    pub fluid: usize,
    pub boundary: usize,
    pub dp: f32,
    pub c0: f32,
    pub steps: u64,
    pub time: f64,
    pub end_time: f64,
    pub wall_s: f64,
    pub samples: Vec<Sample>,
    /// (time at the step's start, its dt) for every step taken.
    pub dts: Vec<(f64, f32)>,
    pub clamped_steps: u64,
    pub excluded: BTreeMap<&'static str, usize>,
    pub error: Option<StepError>,
    /// The injection, once done (None if the case has none, or its step never came).
    pub injected: Option<Injected>,
    /// Why a planned injection was not done.
    pub injection_missed: Option<String>,
    pub written: Option<Written>,
    /// Hydrostatic errors at the end (mid-depth, lowest row): see `measure.rs`.
    pub pressure_error: (Option<f64>, Option<f64>),
}

impl CaseRun {
    /// The smallest dt over steps that began before `until` (all steps if None).
    pub fn dt_min(&self, until: Option<f64>) -> Option<f32> {
        self.dts
            .iter()
            .filter(|(t, _)| until.is_none_or(|u| *t < u))
            .map(|&(_, dt)| dt)
            .reduce(f32::min)
    }

    pub fn excluded_total(&self) -> usize {
        self.excluded.values().sum()
    }
}

/// How the suite runs its cases.
pub struct RunConfig<'a> {
    pub manifest_dir: &'a Path,
    pub backend: Option<&'a str>,
    pub full: bool,
    /// The suite's `--out`: a case that writes puts its files in `<out>/<case>/`.
    pub out: Option<&'a Path>,
}

pub fn run_case(case: &Case, config: &RunConfig) -> Result<CaseRun, CliError> {
    let size: Size = if config.full { case.full } else { case.ci };
    let args = SceneArgs {
        scene: config.manifest_dir.join(&case.scene),
        dp: size.dp,
        backend: config.backend.map(str::to_owned),
    };
    let (mut scene, setup) = load_setup(&args)?;
    if let Some(t) = size.end_time {
        scene.run.end_time = t;
    }
    let pipeline = assemble(&setup, &scene, &args)?;
    let (fluid, boundary) = (setup.fluid, setup.boundary);
    let mut sim = Simulation {
        state: setup.state,
        pipeline,
    };

    let inject = match &case.inject {
        Some(inj) => Some(prepare(case, inj, &mut sim, fluid, boundary)?),
        None => None,
    };
    let mut writer = if case.write {
        Some(Writer::new(
            config.out.map(|d| case_dir(d, case)),
            scene.run.output_interval,
        )?)
    } else {
        None
    };
    let column = Column::of(&sim.state);
    let mut samples = vec![sample(&sim.state)];
    let mut next_sample = case.sample_interval;
    let mut dts = Vec::new();
    let mut injected = None;
    let mut error = None;
    let end = scene.run.end_time;
    let start = Instant::now();
    if let Some(w) = &mut writer {
        w.maybe_write(&mut sim)?;
    }
    while sim.state.time < end {
        let (step, time) = (sim.state.step, sim.state.time);
        if let Some((inj, id, _)) = &inject
            && inj.step == step
        {
            injected = Some(Injected {
                step,
                id: *id,
                field: inj.field,
                time,
            });
        }
        if let Err(e) = sim.step() {
            error = Some(e);
            break;
        }
        dts.push((time, sim.state.dt));
        if sim.state.time >= next_sample || sim.state.time >= end {
            sim.sync();
            samples.push(sample(&sim.state));
            next_sample =
                ((sim.state.time / case.sample_interval).floor() + 1.0) * case.sample_interval;
        }
        if let Some(w) = &mut writer {
            w.maybe_write(&mut sim)?;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    sim.sync();

    let mut injection_missed = None;
    if let Some((inj, id, status)) = &inject {
        if status.missed() {
            injection_missed = Some(format!(
                "particle {id} was not a live fluid particle at step {}",
                inj.step
            ));
            injected = None;
        } else if !status.done() {
            injection_missed = Some(format!(
                "the run ended at step {} before step {}",
                sim.state.step, inj.step
            ));
            injected = None;
        }
    }
    let s = &sim.state;
    let mut excluded = BTreeMap::new();
    for e in &s.exclusions {
        *excluded.entry(e.reason.label()).or_insert(0) += 1;
    }
    // A failed step leaves a state half stepped: its pressures say nothing of a column.
    let pressure_error = match (&column, &error) {
        (Some(c), None) => hydrostatic_errors(s, c),
        _ => (None, None),
    };
    Ok(CaseRun {
        fluid,
        boundary,
        dp: s.params.dp,
        c0: s.params.c0,
        steps: s.step,
        time: s.time,
        end_time: end,
        wall_s,
        samples,
        dts,
        clamped_steps: s.stats.clamped_steps,
        excluded,
        error,
        injected,
        injection_missed,
        written: writer.as_ref().map(Writer::verify),
        pressure_error,
    })
}

/// Sets up a case's injection: done now for step 0 (there is no step before it), else
/// by a stage at the end of the pipeline. Returns it with the particle's id and the
/// stage's status.
fn prepare(
    case: &Case,
    inj: &Injection,
    sim: &mut Simulation,
    fluid: usize,
    boundary: usize,
) -> Result<(Injection, u32, Status), CliError> {
    let id = match inj.particle {
        // Fluid ids follow the boundary ones, in the order the bodies make them.
        Particle::Fluid(n) if (n as usize) < fluid => boundary as u32 + n,
        Particle::Fluid(n) => {
            return Err(CliError::Usage(format!(
                "stress case {}: inject.particle is Fluid({n}), but the scene has {fluid} \
                 fluid particles at dp = {}",
                case.name, sim.state.params.dp
            )));
        }
        Particle::Id(id) => id,
    };
    let stage = Inject {
        step: inj.step,
        id,
        field: inj.field,
        status: Status::default(),
    };
    let status = stage.status.clone();
    if inj.step == 0 {
        stage.apply(&mut sim.state);
    } else {
        sim.pipeline.push(stage, sluice_engine::Backend::Cpu);
    }
    Ok((*inj, id, status))
}

/// Where a case's files go under the suite's `--out`.
pub fn case_dir(out: &Path, case: &Case) -> PathBuf {
    out.join(&case.name)
}
