//! What the GPU parity tests share: an adapter (or a SKIPPED line), a moving scene's
//! state, and the measures of difference between a CPU and a GPU column.

use glam::Vec3;
use sluice_engine::gpu::GpuContext;

/// The adapter, or `None` after a visible SKIPPED line; with SLUICE_REQUIRE_GPU set, no
/// adapter is a failure.
pub fn gpu(test: &str) -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(g) => Some(g),
        Err(e) if std::env::var_os("SLUICE_REQUIRE_GPU").is_some() => {
            panic!("{test}: SLUICE_REQUIRE_GPU is set and {e}")
        }
        Err(e) => {
            println!("SKIPPED {test}: {e}");
            None
        }
    }
}

/// A 2D dam break (dp 0.01) and a 3D one with a box (dp 0.025), as scene texts.
pub const DAM_2D: &str =
    "Scene(name: \"p2\", dimension: 2, domain: (min: [-0.05, -0.05], max: [1.65, 1.2]),
    resolution: Dp(0.01), bodies: [Tank(min: [0.0, 0.0], max: [1.6, 0.7]),
    Fluid(min: [0.0, 0.0], max: [0.4, 0.3])], run: (end_time: 1.0))";
pub const DAM_3D: &str = "Scene(name: \"p3\", dimension: 3,
    domain: (min: [-0.05, -0.05, -0.05], max: [0.85, 0.35, 0.6]), resolution: Dp(0.025),
    bodies: [Tank(min: [0.0, 0.0, 0.0], max: [0.8, 0.3, 0.5]),
    Solid(min: [0.5, 0.1, 0.0], max: [0.6, 0.2, 0.1]),
    Fluid(min: [0.0, 0.0, 0.0], max: [0.25, 0.3, 0.3])], run: (end_time: 1.0))";

/// A scene's state after `steps` CPU steps, with its neighbour list rebuilt.
pub fn moving_state(text: &str, steps: usize) -> sluice_engine::SimState {
    use sluice_engine::{Simulation, scene};
    let path = std::path::Path::new("parity.ron");
    let setup = scene::build(&scene::parse(path, text).unwrap(), path).unwrap();
    let pipeline = sluice_systems::assemble(&setup);
    let mut sim = Simulation {
        state: setup.state,
        pipeline,
    };
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let mut s = sim.state;
    sluice_engine::run_alone(&mut sluice_systems::bin::Bin::default(), &mut s).unwrap();
    sluice_engine::run_alone(&mut sluice_systems::sort::Sort::default(), &mut s).unwrap();
    sluice_engine::run_alone(&mut sluice_systems::reorder::Reorder::default(), &mut s).unwrap();
    sluice_engine::run_alone(&mut sluice_systems::tabulate::Tabulate::default(), &mut s).unwrap();
    s
}

/// The largest difference between two columns, relative to the largest magnitude.
pub fn relative_gap(a: &[f32], b: &[f32]) -> f32 {
    let scale = a.iter().fold(0f32, |m, x| m.max(x.abs())).max(1e-30);
    a.iter().zip(b).fold(0f32, |m, (x, y)| m.max((x - y).abs())) / scale
}

pub fn flat(v: &[Vec3]) -> Vec<f32> {
    v.iter().flat_map(|x| x.to_array()).collect()
}

/// `state` after `system` alone, as a one-stage pipeline on `backend` (on `gpu` for
/// the GPU), with every column brought back to the host: each backend runs the stage
/// as a whole run's executor would.
pub fn one_stage(
    system: impl sluice_engine::System + 'static,
    backend: sluice_engine::Backend,
    state: &sluice_engine::SimState,
    gpu: Option<GpuContext>,
) -> Result<sluice_engine::SimState, sluice_engine::StepError> {
    let mut pipeline = sluice_engine::Pipeline::default();
    pipeline.push(system, backend);
    if let Some(gpu) = gpu {
        pipeline.set_gpu(sluice_engine::gpu::GpuColumns::new(gpu));
    }
    let mut s = state.clone();
    let ran = pipeline.run(&mut s);
    pipeline.sync(&mut s);
    ran.map(|()| s)
}
