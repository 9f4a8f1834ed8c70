//! The runs a score is made of (`sluice validate`): a scene run to its end with its
//! gauges recorded, what each run leaves in its folder (`record.json`) so that it can
//! be scored again without running it, and the score's files.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sluice_engine::driver::{self, Observer, Options, Origin, RunError};
use sluice_engine::output::{whole_series, write_atomic};
use sluice_engine::scene::{Scene, Setup};
use sluice_engine::state::GaugeLog;
use sluice_profiling::score::{
    Experiment, Report, RunCost, Series, draw_charts, summary_table, table,
};

/// What one run leaves in its folder: a 6 s run at 100k particles costs hours, and
/// `--reuse` scores it again from this alone.
#[derive(Debug, Deserialize, Serialize)]
pub struct RunRecord {
    /// The scene as run (overrides applied) and the backend: a record is reused only
    /// when both are the same.
    pub scene: String,
    #[serde(flatten)]
    pub cost: RunCost,
    pub gauges: GaugeLog,
}

impl RunRecord {
    pub fn series(&self) -> Series<'_> {
        Series {
            names: &self.gauges.names,
            times: &self.gauges.times,
            rows: &self.gauges.rows,
        }
    }
}

/// A run's folder: `dp_0.02` on the CPU pipeline, `dp_0.02-gpu+interact-cpu` on
/// another, so runs of several pipelines sit side by side.
pub fn run_folder(dp: f32, backend: &str) -> String {
    if backend == "cpu" {
        format!("dp_{dp}")
    } else {
        format!("dp_{dp}-{}", backend.replace(',', "+").replace('=', "-"))
    }
}

/// One run of a score.
pub struct ScoredRun<'a> {
    /// The scene with its overrides (resolution, end time).
    pub scene: &'a Scene,
    pub path: &'a Path,
    /// The pipeline's backends (the scene's if None).
    pub backend: Option<&'a str>,
    /// Its folder: gauges, checkpoints, the run log and `record.json`.
    pub dir: &'a Path,
    /// Score the record already there instead, if it is of this scene and backend.
    pub reuse: bool,
    /// Go on from the checkpoint there, if it is of this scene.
    pub resume: bool,
}

/// What a run did instead of starting afresh, for the caller to say.
pub enum Note {
    Reusing(PathBuf),
    /// From the checkpoint at this simulated time, in this folder.
    Resuming {
        time: f64,
        dir: PathBuf,
    },
    /// The checkpoint could not be resumed from, and why.
    Afresh(RunError),
}

/// A record left by an earlier run, or `None` when there is none or it cannot be read
/// (then the run is simply done again).
fn read_record(path: &Path) -> Option<RunRecord> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

/// Runs (or reuses) one run of a score and leaves its record.
pub fn record_run(
    run: &ScoredRun,
    setup: Setup,
    note: &mut dyn FnMut(Note),
    watch: &mut [&mut dyn Observer],
) -> Result<RunRecord, RunError> {
    let scene = run.scene;
    let backend = crate::backend_spec(run.backend, scene);
    let key = ron::to_string(scene).map_err(|e| RunError::Other(e.to_string()))?;
    let record_path = run.dir.join("record.json");
    // Compared as scenes, not text, so a field added to the model since (with its
    // default) does not make an old record a stranger.
    let reused = run
        .reuse
        .then(|| read_record(&record_path))
        .flatten()
        .filter(|r| {
            ron::from_str::<Scene>(&r.scene).is_ok_and(|old| &old == scene)
                && r.cost.backend == backend
        });
    if let Some(r) = reused {
        note(Note::Reusing(record_path));
        return Ok(r);
    }
    let mut options = Options::records(Some(run.dir.to_owned()));
    if run.resume && run.dir.join("checkpoint.bin").exists() {
        match driver::load_checkpoint(run.dir, scene, run.path) {
            Ok(checkpoint) => {
                note(Note::Resuming {
                    time: checkpoint.header.time,
                    dir: run.dir.to_owned(),
                });
                options.resume = Some(checkpoint.into());
            }
            Err(e) => note(Note::Afresh(e)),
        }
    }
    let origin = Origin {
        scene,
        path: run.path,
        fluid: setup.fluid,
        boundary: setup.boundary,
    };
    let sim = crate::simulation(setup, scene, run.path, run.backend)?;
    let done = driver::simulate(origin, sim, options, watch)?;
    if let Some(signal) = done.interrupted {
        return Err(RunError::Interrupted {
            signal,
            step: done.sim.state.step,
            time: done.sim.state.time,
            dir: run.dir.to_owned(),
        });
    }
    let s = &done.summary;
    // Over the whole run, its restarts included.
    let steps = done.sim.state.step;
    let record = RunRecord {
        scene: key,
        cost: RunCost {
            scheme: scene.name.clone(),
            backend,
            dp: s.dp,
            fluid: s.fluid,
            particles: s.fluid + s.boundary,
            steps,
            wall_s: done.total_wall_s,
            steps_per_s: steps as f64 / done.total_wall_s,
        },
        gauges: whole_series(&run.dir.join(driver::GAUGES), &done.sim.state.gauges)
            .map_err(RunError::Other)?,
    };
    let json = serde_json::to_string(&record).map_err(|e| RunError::Other(e.to_string()))?;
    write_atomic(&record_path, |w| w.write_all(json.as_bytes()))
        .map_err(RunError::io(&record_path))?;
    Ok(record)
}

/// `validation.json`, `validation.md` and the charts, into `out`.
pub fn write_score(out: &Path, report: &Report, exp: &Experiment) -> Result<(), RunError> {
    std::fs::create_dir_all(out).map_err(RunError::io(out))?;
    let json = serde_json::to_string_pretty(report).map_err(|e| RunError::Other(e.to_string()))?;
    let md = format!("{}\n{}", table(report), summary_table(report));
    for (name, text) in [("validation.json", json), ("validation.md", md)] {
        let path = out.join(name);
        write_atomic(&path, |w| w.write_all(text.as_bytes())).map_err(RunError::io(&path))?;
    }
    draw_charts(out, report, exp).map_err(|e| RunError::Other(e.to_string()))
}
