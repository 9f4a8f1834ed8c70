use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuContext, Kernel};

/// What `shaders/predict.wgsl` binds, binding i at index i; dt is the first word of the
/// time-step column `reduce` wrote.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Read(Field::CellBegin),
    Binding::Read(Field::TimeStep),
    Binding::Read(Field::Acceleration),
    Binding::Read(Field::DensityRate),
    Binding::Write(Field::Position),
    Binding::Write(Field::Velocity),
    Binding::Write(Field::Density),
    Binding::Write(Field::Pressure),
    Binding::Write(Field::PositionPrev),
    Binding::Write(Field::VelocityPrev),
    Binding::Write(Field::DensityPrev),
];

/// The GPU twin of `predict`, one thread per particle.
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "predict.wgsl", BINDINGS)
}
