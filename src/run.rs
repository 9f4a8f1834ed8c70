use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use sluice_engine::gpu::{GpuColumns, GpuContext};
use sluice_engine::output::{Checkpoint, write_atomic, write_snapshot};
use sluice_engine::scene::{self, Resolution, Scene, Setup};
use sluice_engine::{SceneError, Simulation};
use sluice_profiling::{Profile, ProfileLayer};
use tracing_subscriber::layer::SubscriberExt;

use crate::CliError;
use crate::cli::{RunArgs, SceneArgs};
use crate::summary::Summary;

/// Loads a scene, applies the command line's overrides, and builds it.
pub fn load_setup(args: &SceneArgs) -> Result<(Scene, Setup), CliError> {
    let mut scene = scene::load(&args.scene)?;
    if let Some(dp) = args.dp {
        if !(dp.is_finite() && dp > 0.0) {
            return Err(CliError::Usage(format!(
                "--dp is {dp}: expected a particle spacing > 0 in metres"
            )));
        }
        scene.resolution = Resolution::Dp(dp);
    }
    let setup = scene::build(&scene, &args.scene)?;
    Ok((scene, setup))
}

/// The scene's pipeline with the backends it and the command line ask for, and a GPU if
/// any system needs one.
pub fn assemble(
    setup: &Setup,
    scene: &Scene,
    args: &SceneArgs,
) -> Result<sluice_engine::Pipeline, CliError> {
    let mut pipeline = sluice_systems::assemble(setup);
    pipeline.check_order().map_err(CliError::Other)?;
    crate::cli::apply_backends(&mut pipeline, args.backend.as_deref(), scene, &args.scene)?;
    if pipeline.needs_gpu() {
        let gpu = GpuContext::new().map_err(|e| CliError::Other(e.to_string()))?;
        let particles = setup.fluid + setup.boundary;
        gpu.check_fits(particles, setup.state.grid.nkeys() as usize)
            .map_err(|e| CliError::Other(e.to_string()))?;
        pipeline.set_gpu(GpuColumns::new(gpu));
    }
    Ok(pipeline)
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

pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::Other(format!("cannot start the worker threads: {e}")))?;
    pool.install(|| execute(args))
}

/// Makes the output folder and proves it writable before any step runs.
fn prepare_output(dir: &Path) -> Result<(), SceneError> {
    let fail = |source| SceneError::Output {
        path: dir.to_owned(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(fail)?;
    tempfile::NamedTempFile::new_in(dir).map_err(fail)?;
    Ok(())
}

fn execute(args: &RunArgs) -> Result<(), CliError> {
    let (mut scene, setup) = load_setup(&args.scene)?;
    if let Some(t) = args.end_time {
        if !(t.is_finite() && t > 0.0) {
            return Err(CliError::Usage(format!(
                "--end-time is {t}: expected a time > 0 in seconds"
            )));
        }
        scene.run.end_time = t;
    }
    if args.steps == Some(0) {
        return Err(CliError::Usage(
            "--steps is 0: expected at least one step to time".to_owned(),
        ));
    }
    let resume = match &args.restart {
        Some(dir) => {
            if args.no_output {
                return Err(CliError::Usage(
                    "--restart with --no-output: a restart writes on into the run's folder"
                        .to_owned(),
                ));
            }
            scene.run.output = Some(dir.clone());
            Some(crate::restart::load(dir, &scene, &args.scene.scene)?)
        }
        None => None,
    };
    if let Some(out) = &args.out {
        scene.run.output = Some(out.clone());
    }
    if let Some(dir) = &args.profile {
        prepare_output(dir)?;
    }
    let out_dir = scene.output_dir();
    let output = (!args.no_output).then_some(out_dir.as_path());
    let options = Options {
        output,
        snapshots: true,
        quiet: args.json,
        steps: args.steps,
        warmup: args.warmup,
        profiler: !args.no_profiler || args.profile.is_some(),
        trace_steps: args.profile.as_ref().map(|_| args.trace_steps),
        resume,
    };
    let done = simulate(&scene, setup, &args.scene, options)?;
    if let Some(dir) = &args.profile {
        crate::profile::write(dir, &done, &args.scene.scene)?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&done.summary).map_err(|e| CliError::Other(e.to_string()))?
        );
    } else {
        println!("{}", done.summary.to_text());
        if output.is_some() {
            println!(
                "output: {} ({} snapshots, run.log)",
                out_dir.display(),
                done.snapshots
            );
        }
        if let Some(dir) = &args.profile {
            println!("profile: {}", dir.display());
        }
    }
    Ok(())
}

/// How `simulate` runs a scene.
pub struct Options<'a> {
    /// Gauges and the run log go here (nothing is written without it).
    pub output: Option<&'a Path>,
    /// VTK snapshots too, every output interval.
    pub snapshots: bool,
    /// No progress display.
    pub quiet: bool,
    /// Stop after this many timed steps instead of at the end time.
    pub steps: Option<u64>,
    /// Steps run before the clock, the pair count and the profile start.
    pub warmup: u64,
    /// Whether the profiling layer is installed.
    pub profiler: bool,
    /// Keep a Chrome trace of this many steps.
    pub trace_steps: Option<u64>,
    /// Go on from this checkpoint of an earlier run of the same scene.
    pub resume: Option<Checkpoint>,
}

impl Options<'_> {
    /// To the end time, with gauges and the run log in `output`, no snapshots.
    pub fn records(output: Option<&Path>) -> Options<'_> {
        Options {
            output,
            snapshots: false,
            quiet: false,
            steps: None,
            warmup: 0,
            profiler: true,
            trace_steps: None,
            resume: None,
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
}

/// Runs a built scene as `options` say.
pub fn simulate(
    scene: &Scene,
    setup: Setup,
    args: &SceneArgs,
    mut options: Options,
) -> Result<Finished, CliError> {
    let output = options.output;
    if let Some(dir) = output {
        prepare_output(dir)?;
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

    let scene_path = &args.scene;
    let pipeline = assemble(&setup, scene, args)?;
    let (fluid, boundary) = (setup.fluid, setup.boundary);
    let mut sim = Simulation {
        state: setup.state,
        pipeline,
    };
    let mut log = RunLog::new(output);
    let fingerprint = crate::restart::fingerprint(scene);
    let resume = options.resume.take();
    let resumed = resume.is_some();
    let mut snapshots = 0usize;
    let mut wall_before = 0.0;
    if let Some(checkpoint) = resume {
        (snapshots, wall_before) = crate::restart::resume(&mut sim, checkpoint, scene_path)?;
        log.reopen();
        log.push(format!(
            "restart from the checkpoint at step {}, t = {:.6} s",
            sim.state.step, sim.state.time
        ));
    }
    log.push(format!(
        "scene {} ({}D) from {}: {fluid} fluid + {boundary} boundary particles, dp = {}, h = {}, c0 = {}",
        scene.name,
        scene.dimension,
        scene_path.display(),
        sim.state.params.dp,
        sim.state.params.h,
        sim.state.params.c0
    ));

    let end = scene.run.end_time;
    let interval = scene.run.output_interval;
    let checkpointed = std::cell::Cell::new(u64::MAX);
    let began = Instant::now();
    let mut snapshot =
        |sim: &mut Simulation, log: &mut RunLog, vtk: bool| -> Result<(), CliError> {
            let Some(dir) = output else {
                return Ok(());
            };
            let _span = tracing::info_span!("write", category = "output").entered();
            sim.sync();
            let name = if options.snapshots && vtk {
                let name = format!("snap_{snapshots:05}.vtk");
                let path = dir.join(&name);
                write_snapshot(&path, &sim.state.particles, sim.state.time)
                    .map_err(|e| CliError::Other(format!("{}: {e}", path.display())))?;
                snapshots += 1;
                name
            } else {
                "no snapshot".to_owned()
            };
            if !sim.state.gauges.names.is_empty() {
                let path = dir.join("gauges.csv");
                write_atomic(&path, |w| sim.state.gauges.write_csv(w))
                    .map_err(|e| CliError::Other(format!("{}: {e}", path.display())))?;
            }
            let wall_s = wall_before + began.elapsed().as_secs_f64();
            crate::restart::save(dir, sim, &fingerprint, snapshots, wall_s)?;
            checkpointed.set(sim.state.step);
            let s = &sim.state;
            log.push(format!(
                "t = {:.6} s, step {}, dt = {:.3e} s, {name}, {} particles, {} excluded",
                s.time,
                s.step,
                s.dt,
                s.particles.len(),
                s.exclusions.len()
            ));
            log.flush()
        };
    if !resumed {
        snapshot(&mut sim, &mut log, true)?;
    }
    let mut next_output = ((sim.state.time / interval).floor() + 1.0) * interval;

    let progress = Progress::new(&sim, end, options.quiet);
    let mut start = Instant::now();
    let first = sim.state.step;
    let mut from = Counted {
        steps: first,
        pairs: sim.state.stats.pairs,
        first,
    };
    let last_step = options.steps.map(|n| first + n + options.warmup);
    loop {
        let more = match last_step {
            Some(n) => sim.state.step < n,
            None => sim.state.time < end,
        };
        if !more {
            break;
        }
        if let Err(e) = sim.step() {
            progress.finish();
            log.push(format!("error: {e}"));
            log.flush()?;
            return Err(e.into());
        }
        if options.warmup > 0 && sim.state.step == first + options.warmup {
            sim.sync();
            profile.reset();
            from = Counted {
                steps: sim.state.step,
                pairs: sim.state.stats.pairs,
                first,
            };
            start = Instant::now();
        }
        if sim.state.time >= next_output {
            snapshot(&mut sim, &mut log, true)?;
            next_output = ((sim.state.time / interval).floor() + 1.0) * interval;
        }
        progress.update(&sim, start.elapsed());
    }
    sim.sync();
    let wall = start.elapsed();
    progress.finish();
    // The end state too, so a later restart can take the run further.
    if checkpointed.get() != sim.state.step {
        snapshot(&mut sim, &mut log, false)?;
    }
    let summary = Summary::new(scene, &sim, fluid, boundary, wall, &profile, from);
    log.push(summary.to_text());
    log.flush()?;
    Ok(Finished {
        sim,
        summary,
        snapshots,
        profile,
        warmup_steps: from.steps - first,
        total_wall_s: wall_before + began.elapsed().as_secs_f64(),
    })
}

/// The step and pair counts at which timing began: after a restart's checkpoint and
/// any warm-up.
#[derive(Clone, Copy, Default)]
pub struct Counted {
    pub steps: u64,
    pub pairs: u64,
    /// The step this process began at: 0, or a restart's.
    pub first: u64,
}

/// The run log, rewritten whole (atomically) at every snapshot.
struct RunLog {
    path: Option<PathBuf>,
    text: String,
}

impl RunLog {
    fn new(dir: Option<&Path>) -> RunLog {
        RunLog {
            path: dir.map(|d| d.join("run.log")),
            text: String::new(),
        }
    }

    /// Goes on from the run log already in the folder (a restart).
    fn reopen(&mut self) {
        if let Some(text) = self
            .path
            .as_ref()
            .and_then(|p| std::fs::read_to_string(p).ok())
        {
            self.text = text;
        }
    }

    fn push(&mut self, line: String) {
        self.text.push_str(&line);
        self.text.push('\n');
    }

    fn flush(&self) -> Result<(), CliError> {
        match &self.path {
            Some(p) => write_atomic(p, |w| w.write_all(self.text.as_bytes()))
                .map_err(|e| CliError::Other(format!("{}: {e}", p.display()))),
            None => Ok(()),
        }
    }
}

/// A bar on a terminal; a plain line every tenth of the run otherwise.
struct Progress {
    bar: Option<ProgressBar>,
    end: f64,
    quiet: bool,
    /// The step the run began (or restarted) at.
    first_step: u64,
    next_line: std::cell::Cell<f64>,
}

impl Progress {
    fn new(sim: &Simulation, end: f64, quiet: bool) -> Progress {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(1_000_000);
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {msg} ETA {eta}").expect("static template"),
            );
            bar
        });
        Progress {
            bar,
            end,
            quiet,
            first_step: sim.state.step,
            next_line: std::cell::Cell::new(
                ((10.0 * sim.state.time / end).floor() + 1.0) * 0.1 * end,
            ),
        }
    }

    fn update(&self, sim: &Simulation, wall: Duration) {
        let s = &sim.state;
        let rate = (s.step - self.first_step) as f64 / wall.as_secs_f64().max(1e-9);
        let msg = format!(
            "t = {:.4}/{} s, step {}, {:.1} steps/s",
            s.time, self.end, s.step, rate
        );
        if let Some(bar) = &self.bar {
            if s.step.is_multiple_of(10) {
                bar.set_position((1e6 * s.time / self.end).min(1e6) as u64);
                bar.set_message(msg);
            }
        } else if !self.quiet && s.time >= self.next_line.get() {
            eprintln!("{msg}");
            self.next_line.set(self.next_line.get() + 0.1 * self.end);
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
