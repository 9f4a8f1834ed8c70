//! A whole run of a scene as `sluice run` makes it: the profiler, the output folder
//! and its files, a restart, a warm-up left out of the timing, and the summary.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use sluice_profiling::{Profile, ProfileLayer};
use tracing_subscriber::layer::SubscriberExt;

use super::disk;
use super::error::RunError;
use super::interrupt::Interrupt;
use super::lock;
use super::observer::{Observer, Stop, drive};
use super::recorder::Recorder;
use super::restart::{self, Resume};
use super::summary::{Counted, Summary};
use crate::comm::Comm;
use crate::error::SceneError;
use crate::scene::{Scene, Setup};
use crate::simulation::Simulation;

/// The scene a simulation was built from, as the run describes it.
#[derive(Clone, Copy)]
pub struct Origin<'a> {
    pub scene: &'a Scene,
    /// The scene file, as the run log and the profile name it.
    pub path: &'a Path,
    pub fluid: usize,
    pub boundary: usize,
}

impl<'a> Origin<'a> {
    /// How the run log's first line names the scene: what `lock::claim` compares.
    pub fn source(&self) -> String {
        format!(
            "scene {} ({}D) from {}",
            self.scene.name,
            self.scene.dimension,
            self.path.display()
        )
    }

    /// The scene built as `setup`, from the file at `path`.
    pub fn new(scene: &'a Scene, path: &'a Path, setup: &Setup) -> Origin<'a> {
        Origin {
            scene,
            path,
            fluid: setup.fluid,
            boundary: setup.boundary,
        }
    }
}

/// How `simulate` runs a scene.
pub struct Options {
    /// Gauges, checkpoints and the run log go here (nothing is written without it).
    pub output: Option<PathBuf>,
    /// Snapshots too, every output interval.
    pub snapshots: bool,
    /// Stop after this many timed steps instead of at the end time.
    pub steps: Option<u64>,
    /// Steps run before the clock, the pair count and the profile start.
    pub warmup: u64,
    /// Whether the profiling layer is installed.
    pub profiler: bool,
    /// Keep a Chrome trace of this many steps.
    pub trace_steps: Option<u64>,
    /// Go on from this checkpoint of an earlier run of the same scene.
    pub resume: Option<Resume>,
    /// A checkpoint beside each output.
    pub checkpoints: bool,
    /// The other ranks, where `sim` is one rank's part of a distributed run: each
    /// writes its pieces of the files (`Recorder::on_ranks`).
    pub world: Option<Arc<dyn Comm>>,
    /// Whether a run may go into a folder that holds another scene's output (which is
    /// removed first); refused otherwise.
    pub overwrite: bool,
}

impl Options {
    /// To the end time, with gauges, checkpoints and the run log in `output`, no
    /// snapshots.
    pub fn records(output: Option<PathBuf>) -> Options {
        Options {
            output,
            snapshots: false,
            steps: None,
            warmup: 0,
            profiler: true,
            trace_steps: None,
            resume: None,
            checkpoints: true,
            world: None,
            overwrite: false,
        }
    }
}

/// A run that reached its end (time, or step count).
pub struct Finished {
    pub sim: Simulation,
    pub summary: Summary,
    pub snapshots: usize,
    pub profile: Profile,
    pub warmup_steps: u64,
    /// Wall seconds of the whole run, over its restarts, output included.
    pub total_wall_s: f64,
    /// The signal that stopped the run before its end (its end state is the last
    /// checkpoint, where it writes them).
    pub interrupted: Option<usize>,
}

/// Installs the profiling layer as the global subscriber (once per process: a later
/// call returns the installed layer's profile).
pub fn install_profiler() -> Profile {
    let (layer, profile) = ProfileLayer::new();
    let subscriber = tracing_subscriber::registry().with(layer);
    // A second call in one process keeps the first subscriber; so does its profile.
    match tracing::subscriber::set_global_default(subscriber) {
        Ok(()) => {
            let _ = PROFILE.set(profile.clone());
            profile
        }
        Err(_) => PROFILE.get().cloned().unwrap_or(profile),
    }
}

/// The profile of the installed layer, for later runs in the same process.
static PROFILE: std::sync::OnceLock<Profile> = std::sync::OnceLock::new();

/// Makes the output folder and proves it writable before any step runs.
pub fn prepare_output(dir: &Path) -> Result<(), SceneError> {
    let fail = |source| SceneError::Output {
        path: dir.to_owned(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(fail)?;
    tempfile::NamedTempFile::new_in(dir).map_err(fail)?;
    Ok(())
}

/// Drops the warm-up from the timing: the clock, the pair count and the profile
/// start again once it is done.
struct Timing {
    profile: Profile,
    warmup_end: Option<u64>,
    from: Counted,
    start: Instant,
    wall: Duration,
}

impl Observer for Timing {
    fn start(&mut self, _sim: &mut Simulation) -> Result<(), RunError> {
        self.start = Instant::now();
        Ok(())
    }

    fn after_step(&mut self, sim: &mut Simulation, _began: f64) -> Result<(), RunError> {
        if self.warmup_end == Some(sim.state.step) {
            sim.sync();
            self.profile.reset();
            self.from.steps = sim.state.step;
            self.from.pairs = sim.state.stats.pairs;
            self.start = Instant::now();
        }
        Ok(())
    }

    fn finish(&mut self, _sim: &mut Simulation) -> Result<(), RunError> {
        self.wall = self.start.elapsed();
        Ok(())
    }
}

/// Runs `sim` as `options` say; `watch` sees every step after the run's own files are
/// written (a progress display).
pub fn simulate(
    origin: Origin,
    mut sim: Simulation,
    mut options: Options,
    watch: &mut [&mut dyn Observer],
) -> Result<Finished, RunError> {
    let scene = origin.scene;
    let lead = options.world.as_ref().is_none_or(|w| w.rank() == 0);
    // Held to the end of the run: one run per folder.
    let mut _lock = None;
    if let Some(dir) = &options.output {
        prepare_output(dir)?;
        let taken = match lead {
            true => lock::lock(dir).and_then(|file| {
                _lock = Some(file);
                lock::remove_partial(dir).map_err(RunError::io(dir))?;
                match options.resume.is_some() {
                    true => Ok(()),
                    false => lock::claim(dir, &origin.source(), options.overwrite),
                }
            }),
            false => Ok(()),
        };
        // Every rank waits for rank 0's lock and clean-up, and stops if they failed.
        match &options.world {
            Some(w) if w.sum_u64(taken.is_err() as u64) > 0 => {
                return Err(taken.err().unwrap_or_else(|| {
                    RunError::Input(format!(
                        "{}: rank 0 could not take the folder",
                        dir.display()
                    ))
                }));
            }
            _ => taken?,
        }
    }
    let profile = if options.profiler {
        install_profiler()
    } else {
        Profile::default()
    };
    profile.reset();
    if let Some(steps) = options.trace_steps {
        profile.record_trace(steps);
    }

    let began = Instant::now();
    let mut recorder = options.output.as_deref().map(|dir| {
        let r = Recorder::files(dir, scene.run.output_interval);
        let r = match options.world.clone() {
            Some(world) => r.on_ranks(world),
            None => r,
        };
        let r = match options.checkpoints {
            true => r
                .with_restarts(restart::fingerprint(scene), began)
                .checkpoint_every_wall(scene.run.checkpoint_every_wall)
                .keep_checkpoints(scene.run.keep_checkpoints),
            false => r.with_log(),
        };
        if options.snapshots {
            r
        } else {
            r.without_snapshots()
        }
    });
    if let Some(resume) = options.resume.take() {
        let (snapshots, wall_before) = restart::resume(&mut sim, resume, origin.path)?;
        if let Some(r) = &mut recorder {
            r.resumed(snapshots, wall_before, &sim.state)?;
            r.log(format!(
                "restart from the checkpoint at step {}, t = {:.6} s",
                sim.state.step, sim.state.time
            ));
        }
    }
    let (fluid, boundary) = (origin.fluid, origin.boundary);
    if let (Some(dir), true) = (&options.output, lead) {
        let writes = disk::estimate(scene, fluid + boundary, sim.state.time, options.snapshots);
        if let Some(warning) = disk::shortfall(dir, &writes) {
            eprintln!("warning: {warning}");
            if let Some(r) = &mut recorder {
                r.log(format!("warning: {warning}"));
            }
        }
    }
    let params = &sim.state.params;
    let line = format!(
        "{}: {fluid} fluid + {boundary} boundary particles, dp = {}, h = {}, c0 = {}",
        origin.source(),
        params.dp,
        params.h,
        params.c0
    );
    if let Some(r) = &mut recorder {
        r.log(line);
    }

    let first = sim.state.step;
    let mut timing = Timing {
        profile: profile.clone(),
        warmup_end: (options.warmup > 0).then_some(first + options.warmup),
        from: Counted {
            steps: first,
            pairs: sim.state.stats.pairs,
            first,
        },
        start: Instant::now(),
        wall: Duration::ZERO,
    };
    let stop = match options.steps {
        Some(n) => Stop::Step(first + n + options.warmup),
        None => Stop::Time(scene.run.end_time),
    };
    let mut interrupt = Interrupt::new(options.world.clone());
    let mut observers: Vec<&mut dyn Observer> = vec![&mut timing, &mut interrupt];
    if let Some(r) = &mut recorder {
        observers.push(r);
    }
    observers.extend(watch.iter_mut().map(|o| &mut **o as &mut dyn Observer));
    drive(&mut sim, stop, &mut observers)?;

    let from = timing.from;
    let summary = Summary::new(scene, &sim, fluid, boundary, timing.wall, &profile, from);
    let snapshots = recorder.as_ref().map_or(0, Recorder::snapshot_count);
    let total_wall_s = match &mut recorder {
        Some(r) => {
            r.log(summary.to_text());
            r.flush()?;
            r.wall_s().unwrap_or_else(|| began.elapsed().as_secs_f64())
        }
        None => began.elapsed().as_secs_f64(),
    };
    Ok(Finished {
        sim,
        summary,
        snapshots,
        profile,
        warmup_steps: from.steps - first,
        total_wall_s,
        interrupted: interrupt.signal,
    })
}
