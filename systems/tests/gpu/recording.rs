//! An all-GPU step is recorded once: after the first step (which uploads the columns
//! and makes the twins' buffers), a step of a scene that excludes nothing makes one
//! `queue.submit` and no buffer.

use sluice_engine::Simulation;
use sluice_engine::gpu::GpuColumns;

use crate::common::{DAM_2D, assembled, gpu};

#[test]
fn an_all_gpu_step_submits_once_and_makes_no_buffer() {
    let Some(ctx) = gpu("an_all_gpu_step_submits_once_and_makes_no_buffer") else {
        return;
    };
    let mut sim = assembled(DAM_2D);
    sluice_systems::apply_backends(&mut sim.pipeline, "gpu").unwrap();
    sim.pipeline.set_gpu(GpuColumns::new(ctx));
    sim.step().unwrap();
    let counts = |sim: &Simulation| {
        let ctx = &sim.pipeline.gpu().expect("a GPU pipeline").ctx;
        (ctx.submits(), ctx.buffers_created())
    };
    for step in 2..=20 {
        let (submits, buffers) = counts(&sim);
        let excluded = sim.state.exclusions.len();
        sim.step().unwrap();
        let (after_submits, after_buffers) = counts(&sim);
        assert_eq!(sim.state.exclusions.len(), excluded, "step {step} excluded");
        assert_eq!(after_submits - submits, 1, "submits of step {step}");
        assert_eq!(after_buffers - buffers, 0, "buffers made in step {step}");
    }
}
