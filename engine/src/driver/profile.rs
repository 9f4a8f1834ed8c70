//! A run's profile as JSON, tables, charts and a trace (`sluice run --profile DIR`).

use std::path::Path;

use sluice_profiling::{Adapter, Machine, Report, RunFigures, SceneFigures, Throughput};

use super::error::RunError;
use super::simulate::Finished;
use crate::output::write_atomic;

/// The report of a finished run.
pub fn profile_report(done: &Finished, scene_file: &Path) -> Report {
    let s = &done.summary;
    let params = &done.sim.state.params;
    let pipeline = &done.sim.pipeline;
    let adapter = pipeline.gpu().map(|g| Adapter {
        name: g.ctx.info.name.clone(),
        backend: format!("{:?}", g.ctx.info.backend),
        device_type: format!("{:?}", g.ctx.info.device_type),
        driver: format!("{} {}", g.ctx.info.driver, g.ctx.info.driver_info)
            .trim()
            .to_owned(),
        timestamps: g.ctx.timer.is_some(),
    });
    let backend_of = |name: &str| {
        pipeline
            .stages()
            .iter()
            .find(|st| st.system.info().name == name)
            .map(|st| st.backend.to_string())
    };
    Report::new(
        &done.profile,
        SceneFigures {
            name: s.scene.clone(),
            file: scene_file.display().to_string(),
            dimension: s.dimension,
            dp: shortest(params.dp),
            h: shortest(params.h),
            fluid: s.fluid as u64,
            boundary: s.boundary as u64,
            particles: (s.fluid + s.boundary) as u64,
        },
        Machine::this(s.threads, adapter),
        RunFigures {
            rate: Throughput {
                steps: s.steps,
                warmup_steps: done.warmup_steps,
                wall_s: s.wall_s,
                steps_per_s: s.steps_per_s,
                pairs_per_step: s.pairs_per_step,
                pips: s.pips,
            },
            simulated_s: s.simulated_s,
        },
        backend_of,
    )
}

/// The f64 that prints as the f32 does (0.02, not 0.019999999552965164).
fn shortest(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

/// Writes profile.json, profile.md, breakdown.svg, systems.svg and trace.json into
/// `dir`, each whole or not at all.
pub fn write_profile(dir: &Path, done: &Finished, scene_file: &Path) -> Result<(), RunError> {
    let report = profile_report(done, scene_file);
    let chart = |what: &str, svg: Result<String, String>| {
        svg.map_err(|e| RunError::Other(format!("cannot draw the {what} chart: {e}")))
    };
    let mut files = vec![
        ("profile.json", report.to_json()),
        ("profile.md", report.to_markdown()),
        (
            "breakdown.svg",
            chart("breakdown", sluice_profiling::breakdown_svg(&report))?,
        ),
        (
            "systems.svg",
            chart("systems", sluice_profiling::systems_svg(&report))?,
        ),
    ];
    if let Some(trace) = done.profile.chrome_trace() {
        files.push(("trace.json", trace));
    }
    for (name, text) in files {
        let path = dir.join(name);
        write_atomic(&path, |w| w.write_all(text.as_bytes())).map_err(RunError::io(&path))?;
    }
    Ok(())
}
