use sluice_engine::gpu::{Binding, GpuContext, Kernel};

/// What `shaders/predict.wgsl` binds, binding i at index i; dt is the first word of the
/// time-step column `reduce` wrote.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, read(CellBegin), read(TimeStep), read(Acceleration), read(DensityRate),
    write(Position), write(Velocity), write(Density), write(Pressure), write(PositionPrev),
    write(VelocityPrev), write(DensityPrev)
};

/// The GPU twin of `predict`, one thread per particle.
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "predict.wgsl", BINDINGS)
}
