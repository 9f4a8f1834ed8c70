//! `sluice validate`: runs a scene at one or more resolutions and pipelines and scores
//! its gauges against a measured experiment (`sluice_profiling::score`).

use sluice_engine::scene::{self, Resolution};
use sluice_profiling::score::{Experiment, Report, score, table};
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

pub fn validate(args: &ValidateArgs) -> Result<(), CliError> {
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
    let base = scene::load(&args.scene)?;
    if base.gauges.is_empty() {
        return Err(CliError::Usage(format!(
            "{}: the scene has no gauges to compare",
            args.scene.display()
        )));
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| base.output_dir().join("validation"));
    let dps: Vec<Option<f32>> = if args.dp.is_empty() {
        vec![None]
    } else {
        args.dp.iter().map(|&d| Some(d)).collect()
    };
    // Several pipelines make the error-against-cost table compare them, run by run.
    let pipelines: Vec<Option<String>> = match args.backend.as_deref() {
        None => vec![None],
        spec => backend_list(spec)?.into_iter().map(Some).collect(),
    };
    let mut runs = Vec::new();
    for (pipeline, dp) in pipelines
        .iter()
        .flat_map(|b| dps.iter().map(move |&dp| (b, dp)))
    {
        let mut scene = base.clone();
        if let Some(dp) = dp {
            if !(dp.is_finite() && dp > 0.0) {
                return Err(CliError::Usage(format!("--dp {dp}: expected spacings > 0")));
            }
            scene.resolution = Resolution::Dp(dp);
        }
        scene.run.end_time = args.end_time.unwrap_or(hi);
        let setup =
            scene::build(&scene, &args.scene).map_err(|e| e.located(crate::run::overridden(dp)))?;
        let dp = setup.state.params.dp;
        let backend = sluice_systems::backend_spec(pipeline.as_deref(), &scene);
        let dir = out.join(run_folder(dp, &backend));
        eprintln!(
            "validate: dp = {dp}, {} particles, {backend} pipeline, to t = {} s",
            setup.fluid + setup.boundary,
            scene.run.end_time
        );
        let run = ScoredRun {
            scene: &scene,
            path: &args.scene,
            backend: pipeline.as_deref(),
            dir: &dir,
            reuse: args.reuse,
            resume: args.resume,
        };
        let mut progress = Progress::new(scene.run.end_time, false);
        let record = record_run(&run, setup, &mut say, &mut [&mut progress])?;
        runs.push(score(
            record.cost.clone(),
            record.series(),
            &experiment,
            (lo, hi),
        ));
    }
    let report = Report {
        scene: base.name.clone(),
        experiment: args.experiment.display().to_string(),
        window: (lo, hi),
        runs,
    };
    write_score(&out, &report, &experiment)?;
    println!("{}", table(&report));
    println!("output: {}", out.display());
    Ok(())
}
