use crate::CliError;
use crate::cli::PlanArgs;
use crate::run::load_setup;
use sluice_engine::scene::{Integrator, SceneBody};
use sluice_engine::{Pipeline, driver};

/// `sluice plan`: the pipeline, one system a line, as it would run.
pub fn plan(plan: &PlanArgs) -> Result<(), CliError> {
    let args = &plan.scene;
    let (scene, setup) = load_setup(args)?;
    let mut pipeline = sluice_systems::assemble(&setup);
    crate::cli::apply_backends(&mut pipeline, args.backend.as_deref(), &scene, &args.scene)?;
    println!(
        "scene {} ({}D): {} fluid + {} boundary particles, dp = {}, h = {:.6}, c0 = {:.3}",
        scene.name,
        scene.dimension,
        setup.fluid,
        setup.boundary,
        setup.state.params.dp,
        setup.state.params.h,
        setup.state.params.c0,
    );
    let footprint = sluice_engine::scene::check(&scene, &args.scene)?;
    println!(
        "memory: about {} bytes at the peak of a CPU run ({} particles, {} cells)",
        sluice_engine::scene::memory::need(&scene, &footprint),
        footprint.particles(),
        footprint.cells
    );
    println!(
        "gpu: about {} bytes of device memory on a discrete GPU ({} a particle; an \
         adapter that shares the host's memory takes them, and its own, from it)",
        sluice_engine::scene::memory::gpu_need(footprint.particles(), false),
        sluice_engine::scene::memory::GPU_PER_PARTICLE
    );
    let writes = driver::estimate_writes(&scene, footprint.particles(), 0.0, true);
    println!(
        "disk: about {} bytes to the end time ({} snapshots of {}, checkpoints of {}, {} of \
         gauges)",
        writes.total(),
        writes.snapshots,
        writes.snapshot_bytes,
        writes.checkpoint_bytes,
        writes.gauge_bytes
    );
    let mut query = setup.world.query::<&SceneBody>();
    let mut bodies: Vec<&SceneBody> = query.iter().collect();
    bodies.sort_by_key(|b| b.index);
    let dim = scene.dimension as usize;
    for b in bodies {
        println!(
            "body {} ({:?}): {:?}..{:?}, {} particles (ids {}..{}), {} wall faces",
            b.index,
            b.shape,
            &b.bounds.0.to_array()[..dim],
            &b.bounds.1.to_array()[..dim],
            b.particles(),
            b.ids.start,
            b.ids.end,
            b.faces.len(),
        );
    }
    if scene.physics.integrator == Integrator::Symplectic {
        println!("{}", halves(&pipeline));
    }
    println!(
        "{:<3} {:<10} {:<4} {:<7} {:<15} {:<40} writes",
        "#", "system", "cat", "backend", "when", "reads"
    );
    for (i, stage) in pipeline.stages().iter().enumerate() {
        let info = stage.system.info();
        let list =
            |f: &[sluice_engine::Field]| f.iter().map(|f| f.as_str()).collect::<Vec<_>>().join(",");
        println!(
            "{:<3} {:<10} {:<4} {:<7} {:<15} {:<40} {}",
            i + 1,
            info.name,
            info.category.as_str(),
            stage.backend.to_string(),
            stage.system.schedule().to_string(),
            list(&info.reads),
            list(&info.writes),
        );
    }
    pipeline.check_order().map_err(CliError::Other)?;
    match plan.ranks {
        Some(ranks) => crate::partition::print(&setup, ranks),
        None => Ok(()),
    }
}

/// Where Symplectic's two halves are in the stage list (numbered as printed): each
/// from its sweep to its update, both on the step's one neighbour list.
fn halves(pipeline: &Pipeline) -> String {
    let names: Vec<&str> = pipeline
        .stages()
        .iter()
        .map(|s| s.system.info().name)
        .collect();
    let at = |name: &str, from: usize| {
        names[from..]
            .iter()
            .position(|n| *n == name)
            .map_or(0, |i| from + i + 1)
    };
    let first = at("interact", 0);
    let predict = at("predict", 0);
    let second = at("interact", predict);
    let correct = at("correct", 0);
    format!(
        "integrator Symplectic: 2 interaction sweeps a step on one neighbour list, \
         predictor stages {first}-{predict}, corrector stages {second}-{correct}"
    )
}
