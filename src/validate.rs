//! `sluice validate`: runs one or more scenes (schemes) at one or more resolutions and
//! pipelines and scores their gauges against a measured experiment
//! (`sluice_profiling::score`).

use sluice_engine::driver::RunError;
use sluice_engine::scene::{self, Resolution};
use sluice_profiling::score::{Experiment, Report, score, summary_table, table};
use sluice_systems::score_run::{Note, ScoredRun, record_run, run_folder, write_score};

use crate::CliError;
use crate::bench::backend_list;
use crate::cli::ValidateArgs;
use crate::progress::Progress;

fn say(note: Note) {
    match note {
        Note::Reusing(path) => eprintln!("validate: reusing {}", path.display()),
        Note::Resuming { time, dir } => eprintln!(
            "validate: going on from the checkpoint at t = {time:.4} s in {}",
            dir.display()
        ),
        Note::Afresh(e) => eprintln!("validate: starting afresh: {e}"),
    }
}

/// A run a signal stopped: the command exits as the shell reports the signal, and the
/// same command with `--resume` goes on from where it stopped.
fn stopped(e: RunError) -> CliError {
    match e {
        RunError::Interrupted { signal, .. } => CliError::Interrupted {
            signal,
            message: format!("{e}: go on with the same `sluice validate` and `--resume`"),
        },
        e => e.into(),
    }
}

/// SIGINT and SIGTERM (a scheduler's time limit) stop the run under way at the end of
/// a step with its checkpoint written, as `sluice run` does, so `--resume` loses none of
/// an hours-long run.
pub fn validate(args: &ValidateArgs) -> Result<(), CliError> {
    crate::run::catch_signals()?;
    let experiment =
        Experiment::load(&args.experiment).map_err(|e| CliError::Usage(e.to_string()))?;
    let (lo, hi) = match args.window[..] {
        [lo, hi] if lo < hi => (lo, hi),
        _ => {
            return Err(CliError::Usage(format!(
                "--window is {:?}: expected two times lo,hi with lo < hi",
                args.window
            )));
        }
    };
    let mut bases = Vec::with_capacity(args.scenes.len());
    for path in &args.scenes {
        let base = scene::load(path)?;
        if base.gauges.is_empty() {
            return Err(CliError::Usage(format!(
                "{}: the scene has no gauges to compare",
                path.display()
            )));
        }
        if bases
            .iter()
            .any(|(b, _): &(scene::Scene, _)| b.name == base.name)
        {
            return Err(CliError::Usage(format!(
                "{}: another scene is also named `{}`; their runs would share a folder",
                path.display(),
                base.name
            )));
        }
        bases.push((base, path));
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| bases[0].0.output_dir().join("validation"));
    let dps: Vec<Option<f32>> = if args.dp.is_empty() {
        vec![None]
    } else {
        args.dp.iter().map(|&d| Some(d)).collect()
    };
    if let Some(dp) = args.dp.iter().find(|dp| !(dp.is_finite() && **dp > 0.0)) {
        return Err(CliError::Usage(format!("--dp {dp}: expected spacings > 0")));
    }
    // Several pipelines make the error-against-cost table compare them, run by run.
    let pipelines: Vec<Option<String>> = match args.backend.as_deref() {
        None => vec![None],
        spec => backend_list(spec)?.into_iter().map(Some).collect(),
    };
    let mut runs = Vec::new();
    for (base, path) in &bases {
        // One scene keeps the folders earlier validations left, so `--reuse` finds them.
        let scene_out = match bases.len() {
            1 => out.clone(),
            _ => out.join(&base.name),
        };
        for (pipeline, &dp) in pipelines
            .iter()
            .flat_map(|b| dps.iter().map(move |dp| (b, dp)))
        {
            let mut scene = base.clone();
            if let Some(dp) = dp {
                scene.resolution = Resolution::Dp(dp);
            }
            scene.run.end_time = args.end_time.unwrap_or(hi);
            let mut setup =
                scene::build(&scene, path).map_err(|e| e.located(crate::run::overridden(dp)))?;
            setup.state.lanes = crate::run::lanes(args.simd)?;
            let dp = setup.state.params.dp;
            let backend = sluice_systems::backend_spec(pipeline.as_deref(), &scene);
            let dir = scene_out.join(run_folder(dp, &backend));
            eprintln!(
                "validate: {}, dp = {dp}, {} particles, {backend} pipeline, to t = {} s",
                scene.name,
                setup.fluid + setup.boundary,
                scene.run.end_time
            );
            let run = ScoredRun {
                scene: &scene,
                path,
                backend: pipeline.as_deref(),
                dir: &dir,
                reuse: args.reuse,
                resume: args.resume,
            };
            let mut progress = Progress::new(scene.run.end_time, false);
            let record =
                record_run(&run, setup, &mut say, &mut [&mut progress]).map_err(stopped)?;
            runs.push(score(
                record.cost.clone(),
                record.series(),
                &experiment,
                (lo, hi),
            ));
        }
    }
    let report = Report {
        scene: bases
            .iter()
            .map(|(b, _)| b.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        experiment: args.experiment.display().to_string(),
        window: (lo, hi),
        runs,
    };
    write_score(&out, &report, &experiment)?;
    println!("{}\n{}", table(&report), summary_table(&report));
    println!("output: {}", out.display());
    Ok(())
}
