use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuContext, Kernel};

/// What `shaders/mirror.wgsl` binds, binding i at index i. The boundary's range comes
/// from `cell_begin` on the GPU; rho and press are full columns: the fluid's densities
/// are read, the boundary's written.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Read(Field::Position),
    Binding::Read(Field::GhostOffset),
    Binding::Read(Field::CellBegin),
    Binding::Write(Field::Density),
    Binding::Write(Field::Pressure),
];

/// The GPU twin of `mirror`, one thread per particle (every particle is an upper bound
/// on the boundary ones).
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "mirror.wgsl", BINDINGS)
}
