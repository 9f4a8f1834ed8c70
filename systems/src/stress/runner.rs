//! Runs one case: builds its scene at the chosen size and backends, steps it to its
//! end time or its first error (doing the case's injection on the way), and keeps what
//! the report and the expectations need.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use sluice_engine::driver::{Clock, Observer, Recorder, RunError, Stop, drive};
use sluice_engine::scene::{self, Resolution};
use sluice_engine::{Simulation, StepError};

pub use super::inject::Injected;
use super::inject::{Injector, Status};
use super::manifest::{Case, Injection, Particle, Size};
use super::measure::{Column, Sample, hydrostatic_errors, sample};
use super::outputs::{Written, verify};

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

/// The samples of a case: the fluid at the start, at the first step at or after each
/// sample interval and at the end, and every step's dt.
struct Sampler {
    clock: Clock,
    end: f64,
    samples: Vec<Sample>,
    /// (time at the step's start, its dt) for every step taken.
    dts: Vec<(f64, f32)>,
}

impl Observer for Sampler {
    fn start(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        sim.sync();
        self.samples.push(sample(&sim.state));
        self.clock = Clock::after(self.clock.interval(), sim.state.time);
        Ok(())
    }

    fn after_step(&mut self, sim: &mut Simulation, began: f64) -> Result<(), RunError> {
        self.dts.push((began, sim.state.dt));
        let t = sim.state.time;
        if self.clock.tick(t) || t >= self.end {
            sim.sync();
            self.samples.push(sample(&sim.state));
        }
        Ok(())
    }
}

pub fn run_case(case: &Case, config: &RunConfig) -> Result<CaseRun, RunError> {
    let size: Size = if config.full { case.full } else { case.ci };
    let path = config.manifest_dir.join(&case.scene);
    let mut scene = scene::load(&path)?;
    if let Some(dp) = size.dp {
        scene.resolution = Resolution::Dp(dp);
    }
    // A case's own dp is not the file's: an error on it points at no line.
    let overridden: &[&str] = size.dp.map_or(&[], |_| &["resolution"]);
    let setup = scene::build(&scene, &path).map_err(|e| e.located(overridden))?;
    if let Some(t) = size.end_time {
        scene.run.end_time = t;
    }
    let (fluid, boundary) = (setup.fluid, setup.boundary);
    let mut sim = crate::simulation(setup, &scene, &path, config.backend)?;

    let mut injector = match &case.inject {
        Some(inj) => Some(prepare(case, inj, &sim, fluid, boundary)?),
        None => None,
    };
    // Without `--out`, a temporary folder, removed once its files are checked.
    let (mut recorder, _temp) = if case.write {
        let fail = |d: &Path, e: std::io::Error| {
            RunError::Other(format!(
                "{}: cannot write the case's output: {e}",
                d.display()
            ))
        };
        let (dir, temp) = match config.out {
            Some(d) => {
                let dir = case_dir(d, case);
                std::fs::create_dir_all(&dir).map_err(|e| fail(&dir, e))?;
                (dir, None)
            }
            None => {
                let t = tempfile::tempdir().map_err(|e| fail(&std::env::temp_dir(), e))?;
                (t.path().to_owned(), Some(t))
            }
        };
        let recorder = Recorder::files(&dir, scene.run.output_interval).noting_snapshots();
        (Some(recorder), temp)
    } else {
        (None, None)
    };
    let column = Column::of(&sim.state);
    let end = scene.run.end_time;
    let mut sampler = Sampler {
        clock: Clock::new(case.sample_interval),
        end,
        samples: Vec::new(),
        dts: Vec::new(),
    };
    let start = Instant::now();
    let mut observers: Vec<&mut dyn Observer> = Vec::new();
    if let Some(i) = &mut injector {
        observers.push(i);
    }
    observers.push(&mut sampler);
    if let Some(r) = &mut recorder {
        observers.push(r);
    }
    let error = match drive(&mut sim, Stop::Time(end), &mut observers) {
        Ok(()) => None,
        Err(RunError::Step(e)) => Some(e),
        Err(e) => return Err(e),
    };
    let wall_s = start.elapsed().as_secs_f64();
    sim.sync();

    let mut injection_missed = None;
    let mut injected = None;
    if let Some(inj) = &injector {
        let step = inj.injection.step;
        match inj.status {
            Status::NotLive => {
                injection_missed = Some(format!(
                    "particle {} was not a live fluid particle at step {step}",
                    inj.id
                ));
            }
            Status::Pending => {
                injection_missed = Some(format!(
                    "the run ended at step {} before step {step}",
                    sim.state.step
                ));
            }
            Status::Done => injected = inj.injected,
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
        samples: sampler.samples,
        dts: sampler.dts,
        clamped_steps: s.stats.clamped_steps,
        excluded,
        error,
        injected,
        injection_missed,
        written: recorder.as_ref().map(verify),
        pressure_error,
    })
}

/// Finds the injection's particle: its id, with the injector that writes it.
fn prepare(
    case: &Case,
    inj: &Injection,
    sim: &Simulation,
    fluid: usize,
    boundary: usize,
) -> Result<Injector, RunError> {
    let id = match inj.particle {
        // Fluid ids follow the boundary ones, in the order the bodies make them.
        Particle::Fluid(n) if (n as usize) < fluid => boundary as u32 + n,
        Particle::Fluid(n) => {
            return Err(RunError::Input(format!(
                "stress case {}: inject.particle is Fluid({n}), but the scene has {fluid} \
                 fluid particles at dp = {}",
                case.name, sim.state.params.dp
            )));
        }
        Particle::Id(id) => id,
    };
    Ok(Injector {
        injection: *inj,
        id,
        status: Status::default(),
        injected: None,
    })
}

/// Where a case's files go under the suite's `--out`.
pub fn case_dir(out: &Path, case: &Case) -> PathBuf {
    out.join(&case.name)
}
