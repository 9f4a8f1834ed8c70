//! A GPU twin is handed only the columns its system declares, as its CPU twin's view
//! is: a twin that binds another fails at once, naming the system and the field, rather
//! than reading a copy the executor did not keep current.

use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Backend, Field, Pipeline, StepError, System, SystemInfo, View, declare};

use crate::common::{DAM_2D, gpu, setup};

/// Declares that it reads positions; its GPU twin binds the velocities too.
struct BindsUndeclared(SystemInfo);

impl System for BindsUndeclared {
    fn info(&self) -> &SystemInfo {
        &self.0
    }

    fn run_cpu(&mut self, _: &mut View) -> Result<(), StepError> {
        Ok(())
    }

    fn run_gpu(&mut self, _: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        assert!(g.buffer(Field::Position).size() > 0);
        assert!(g.buffer(Field::Velocity).size() > 0);
        Ok(())
    }
}

#[test]
fn a_gpu_twin_binding_an_undeclared_column_is_caught_and_named() {
    let Some(ctx) = gpu("a_gpu_twin_binding_an_undeclared_column_is_caught_and_named") else {
        return;
    };
    let mut s = setup(DAM_2D).state;
    let mut pipeline = Pipeline::default();
    pipeline.push(
        BindsUndeclared(declare!("planted", Su).reads(&[Field::Position]).gpu()),
        Backend::Gpu,
    );
    // The velocities are on the GPU (as an earlier stage would leave them): only the
    // declaration keeps the planted twin from them.
    let mut g = GpuColumns::new(ctx);
    g.to_device(&s, Field::Velocity);
    pipeline.set_gpu(g);
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| pipeline.run(&mut s)));
    let payload = caught.expect_err("the planted twin's step panics");
    let message = payload
        .downcast_ref::<String>()
        .cloned()
        .unwrap_or_default();
    assert!(
        message.contains("system `planted` binds `vel` on the GPU, which it does not declare"),
        "{message}"
    );
}
