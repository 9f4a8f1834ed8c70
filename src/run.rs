//! `sluice run`: a scene with the command line's overrides, through the engine's
//! driver, and its summary printed.

use std::path::Path;
use std::sync::Arc;

use sluice_engine::comm::Comm;
use sluice_engine::driver::{self, Options, Origin, RankShare, Resume};
use sluice_engine::output::whole_series;
use sluice_engine::scene::{self, Resolution, Scene, Setup};
use sluice_engine::{GaugeLog, Lanes};

use crate::CliError;
use crate::cli::{RunArgs, SceneArgs};
use crate::progress::Progress;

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
    // Before the build allocates: a scene too big for this machine is refused here.
    let footprint =
        scene::check(&scene, &args.scene).map_err(|e| e.located(overridden(args.dp)))?;
    scene::memory::fits(&scene, &footprint, &scene::memory::limits())
        .map_err(|e| CliError::Usage(format!("{}: {e}", args.scene.display())))?;
    let mut setup =
        scene::build(&scene, &args.scene).map_err(|e| e.located(overridden(args.dp)))?;
    setup.state.lanes = lanes(args.simd)?;
    Ok((scene, setup))
}

/// The lane width `--simd` asks for, checked against this CPU; else the widest it has.
pub fn lanes(simd: Option<Lanes>) -> Result<Lanes, CliError> {
    match simd {
        Some(l) => l
            .checked()
            .map_err(|e| CliError::Usage(format!("--simd {l}: {e}"))),
        None => Ok(Lanes::best()),
    }
}

/// The scene fields a `--dp` sets: an error on them is the command line's, not the
/// file's, and points at no line.
pub fn overridden(dp: Option<f32>) -> &'static [&'static str] {
    match dp {
        Some(_) => &["resolution"],
        None => &[],
    }
}

/// `world`: the other ranks, where this process is one of several.
pub fn run(args: &RunArgs, world: Option<Arc<dyn Comm>>) -> Result<(), CliError> {
    catch_signals()?;
    in_pool(args.threads, || execute(args, world))
}

/// SIGINT and SIGTERM end the run at the end of its step, with a checkpoint and the
/// summary (`driver::interrupt_requests`); a second one exits at once, as the shell
/// reports a signal (128 + its number), leaving the last checkpoint as it was.
pub fn catch_signals() -> Result<(), CliError> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    use signal_hook::flag;
    let requests = driver::interrupt_requests();
    let again = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let fail = |e: std::io::Error| CliError::Other(format!("cannot catch signals: {e}"));
    for signal in [SIGINT, SIGTERM] {
        flag::register_conditional_shutdown(signal, 128 + signal, again.clone()).map_err(fail)?;
        flag::register(signal, again.clone()).map_err(fail)?;
        flag::register_usize(signal, requests.clone(), signal as usize).map_err(fail)?;
    }
    Ok(())
}

/// The command that goes on from the checkpoint in `dir`, as `args` ran the scene.
fn going_on(dir: &Path, args: &RunArgs) -> String {
    let mut command = format!("sluice run {}", args.scene.scene.display());
    if let Some(dp) = args.scene.dp {
        command += &format!(" --dp {dp}");
    }
    if let Some(t) = args.end_time {
        command += &format!(" --end-time {t}");
    }
    format!("{command} --restart {}", dir.display())
}

/// A run the GPU failed under, with the command that goes on from its last checkpoint
/// on the CPU.
fn on_the_cpu(e: driver::RunError, out: Option<&Path>, args: &RunArgs) -> CliError {
    match (&e, out) {
        (driver::RunError::Step(sluice_engine::StepError::Device { .. }), Some(dir)) => {
            CliError::Other(format!("{e}:\n  {} --backend cpu", going_on(dir, args)))
        }
        _ => e.into(),
    }
}

/// The error that ends a run a signal stopped, with the command that goes on from it.
fn interrupted(
    signal: usize,
    done: &driver::Finished,
    out: Option<&Path>,
    args: &RunArgs,
) -> CliError {
    let s = &done.sim.state;
    let message = match out {
        Some(dir) => {
            let e = driver::RunError::Interrupted {
                signal,
                step: s.step,
                time: s.time,
                dir: dir.to_owned(),
            };
            format!("{e}: go on with `{}`", going_on(dir, args))
        }
        None => format!(
            "{}; with --no-output nothing was kept to go on from",
            driver::stopped_at(signal, s.step, s.time)
        ),
    };
    CliError::Interrupted { signal, message }
}

/// Runs `f` on `threads` worker threads (None: as many as there are cores).
pub fn in_pool(
    threads: Option<usize>,
    f: impl FnOnce() -> Result<(), CliError> + Send,
) -> Result<(), CliError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::Other(format!("cannot start the worker threads: {e}")))?
        .install(f)
}

fn execute(args: &RunArgs, world: Option<Arc<dyn Comm>>) -> Result<(), CliError> {
    let (mut scene, mut setup) = load_setup(&args.scene)?;
    if args.overlap {
        (scene.run.overlap, setup.overlap) = (true, true);
    }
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
            scene.run.output = Some(driver::restart_target(dir).0);
            Some(driver::load_checkpoint(dir, &scene, &args.scene.scene)?)
        }
        None => None,
    };
    if let Some(out) = &args.out {
        scene.run.output = Some(out.clone());
    }
    if let Some(dir) = &args.profile {
        driver::prepare_output(dir)?;
    }
    let out_dir = scene.output_dir();
    // Every rank of a distributed run writes its pieces; rank 0 what names them, and
    // `gauges.csv` and `run.log` (the gauges are collected over the ranks).
    let lead = world.as_ref().is_none_or(|w| w.rank() == 0);
    let output = (!args.no_output).then(|| out_dir.clone());
    let wrote = output.is_some() && lead;
    let origin = Origin {
        scene: &scene,
        path: &args.scene.scene,
        fluid: setup.fluid,
        boundary: setup.boundary,
    };
    let (sim, resume) = match world.clone() {
        Some(world) => {
            let how = (
                &scene,
                args.scene.scene.as_path(),
                args.scene.backend.as_deref(),
            );
            sluice_systems::simulation_on_ranks(setup, world, resume, how)?
        }
        None => {
            let sim = sluice_systems::simulation(
                setup,
                &scene,
                &args.scene.scene,
                args.scene.backend.as_deref(),
            )?;
            (sim, resume.map(Resume::from))
        }
    };
    let options = Options {
        output,
        snapshots: true,
        steps: args.steps,
        warmup: args.warmup,
        profiler: !args.no_profiler || args.profile.is_some(),
        trace_steps: args.profile.as_ref().map(|_| args.trace_steps),
        resume,
        checkpoints: true,
        world: world.clone(),
        overwrite: args.overwrite,
    };
    let mut progress = Progress::new(scene.run.end_time, args.json || !lead);
    let mut done = driver::simulate(origin, sim, options, &mut [&mut progress])
        .map_err(|e| on_the_cpu(e, (!args.no_output).then_some(out_dir.as_path()), args))?;
    if let Some(world) = &world {
        let own = done.summary.own_share(&done.sim);
        sum_over_ranks(&mut done.summary, own, world.as_ref());
    }
    let stopped = done.interrupted.map(|signal| {
        interrupted(
            signal,
            &done,
            (!args.no_output).then_some(out_dir.as_path()),
            args,
        )
    });
    if !lead {
        return stopped.map_or(Ok(()), Err);
    }
    if let Some(dir) = &args.profile {
        driver::write_profile(dir, &done, &args.scene.scene)?;
    }
    if wrote {
        let log = whole_series(&out_dir.join(driver::GAUGES), &done.sim.state.gauges)
            .map_err(CliError::Other)?;
        plot_forces(&out_dir, &scene, &log)?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&done.summary).map_err(|e| CliError::Other(e.to_string()))?
        );
    } else {
        println!("{}", done.summary.to_text());
        if wrote {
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
    stopped.map_or(Ok(()), Err)
}

/// The summary of every rank's part as one: pairs and exclusions summed (the pairs
/// include those of each rank's halo, which it computes and one process does not), the
/// clock and the wall time the lead rank's.
fn sum_over_ranks(s: &mut driver::Summary, own: RankShare, world: &dyn Comm) {
    let steps = s.steps.max(1) as f64;
    let pairs = world.sum_u64((s.pairs_per_step * steps).round() as u64);
    s.pairs_per_step = pairs as f64 / steps;
    s.pips = if s.wall_s > 0.0 {
        pairs as f64 / s.wall_s
    } else {
        0.0
    };
    s.excluded = world.sum_u64(s.excluded as u64) as usize;
    s.ranks = gather(own, world);
}

/// Every rank's share, in rank order, on every rank: each fills its own row of a
/// table the reduction sums (times in nanoseconds, exactly).
fn gather(own: RankShare, world: &dyn Comm) -> Vec<RankShare> {
    const ROW: usize = 4;
    let mut table = vec![0u64; ROW * world.size()];
    let nanos = |s: f64| (s * 1e9).round() as u64;
    table[ROW * world.rank()..][..ROW].copy_from_slice(&[
        own.fluid as u64,
        own.boundary as u64,
        nanos(own.busy_s),
        nanos(own.comm_s),
    ]);
    world.sum_u64s(&mut table);
    table
        .chunks(ROW)
        .map(|r| RankShare {
            fluid: r[0] as usize,
            boundary: r[1] as usize,
            busy_s: r[2] as f64 * 1e-9,
            comm_s: r[3] as f64 * 1e-9,
        })
        .collect()
}

/// `force_<name>.svg` beside `gauges.csv` for each force gauge: its components against
/// time, the chart a designer looks at first.
fn plot_forces(dir: &Path, scene: &Scene, log: &GaugeLog) -> Result<(), CliError> {
    let unit = if scene.dimension == 2 {
        "force per metre of depth (N/m)"
    } else {
        "force (N)"
    };
    for gauge in &scene.gauges.forces {
        let prefix = format!("{}_F", gauge.name);
        let lines: Vec<(&str, Vec<f64>)> = log
            .names
            .iter()
            .enumerate()
            .filter(|(_, n)| n.starts_with(&prefix))
            .map(|(i, n)| (n.as_str(), log.rows.iter().map(|r| r[i] as f64).collect()))
            .collect();
        if log.times.is_empty() || lines.is_empty() {
            continue;
        }
        let series: Vec<(&str, &[f64], &[f64])> = lines
            .iter()
            .map(|(n, v)| (*n, log.times.as_slice(), v.as_slice()))
            .collect();
        let path = dir.join(format!("force_{}.svg", gauge.name));
        sluice_profiling::score::plot_series(&path, &gauge.name, unit, &series)
            .map_err(|e| CliError::Other(e.to_string()))?;
    }
    Ok(())
}
