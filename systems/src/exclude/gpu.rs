use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuContext, Kernel};

/// What `shaders/exclude.wgsl` binds, binding i at index i; the counts of what it marks
/// are added to the counters.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Read(Field::CellBegin),
    Binding::Read(Field::Position),
    Binding::Read(Field::Velocity),
    Binding::Read(Field::Density),
    Binding::Write(Field::Kind),
    Binding::Counters,
];

/// The GPU twin of `exclude`, one thread per particle.
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "exclude.wgsl", BINDINGS)
}
