//! The experiment the design exists for: a scene from its RON file, its pipeline with
//! one system swapped, run through the engine's driver, its profile and gauges read.
//! Here the Shepard filter runs every 5 steps instead of the scene's 30.
//!
//! `cargo run --release --example swap_a_system`

use std::error::Error;
use std::path::Path;

use sluice_engine::Simulation;
use sluice_engine::driver::{self, Options, Origin};
use sluice_engine::scene::{self, Resolution};
use sluice_systems::filter::Filter;

/// What a run tells: its steps, how often the filter ran, and the gauges' last row.
pub struct Outcome {
    pub steps: u64,
    pub filter_runs: u64,
    pub gauges: Vec<(String, f32)>,
}

/// The 2D SPHERIC dam break, coarse and short, on the scene's own pipeline or with
/// its Shepard filter run every `filter_every` steps.
pub fn experiment(filter_every: Option<u32>) -> Result<Outcome, Box<dyn Error>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/spheric_test2_2d.ron");
    let mut scene = scene::load(&path)?;
    scene.resolution = Resolution::Dp(0.04);
    scene.run.end_time = 0.05;
    let setup = scene::build(&scene, &path)?;
    let mut pipeline = sluice_systems::assemble(&setup);
    for stage in pipeline.stages_mut() {
        if let (Some(every), "filter") = (filter_every, stage.system.info().name) {
            stage.system = Box::new(Filter::new(every));
        }
    }
    let origin = Origin::new(&scene, &path, &setup);
    let (state, pipeline) = (setup.state, pipeline);
    let sim = Simulation { state, pipeline };
    let done = driver::simulate(origin, sim, Options::records(None), &mut [])?;
    let rows = done.profile.rows();
    let filter = rows.iter().find(|r| r.name == "filter");
    let gauges = &done.sim.state.gauges;
    let last = gauges.rows.last().cloned().unwrap_or_default();
    Ok(Outcome {
        steps: done.summary.steps,
        filter_runs: filter.map_or(0, |r| r.count),
        gauges: gauges.names.iter().cloned().zip(last).collect(),
    })
}

pub fn main() -> Result<(), Box<dyn Error>> {
    for every in [None, Some(5)] {
        let o = experiment(every)?;
        let which = every.map_or("the scene's filter".to_owned(), |n| format!("every {n}"));
        let (steps, runs, gauges) = (o.steps, o.filter_runs, o.gauges);
        println!("{which}: {steps} steps, filter ran {runs} times; gauges {gauges:?}");
    }
    Ok(())
}
