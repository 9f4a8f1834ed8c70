use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuContext, Kernel};

/// What `shaders/confine.wgsl` binds, binding i at index i: the system's columns less
/// the density, which the continuity of a boundary particle does not use. The
/// boundary's range comes from `cell_begin` on the GPU; the pairs are added to the
/// counters. Outputs are full columns, of which only the boundary's entries are written.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Read(Field::Position),
    Binding::Read(Field::Velocity),
    Binding::Read(Field::CellKey),
    Binding::Read(Field::CellBegin),
    Binding::Write(Field::DensityRate),
    Binding::Write(Field::ViscMax),
    Binding::Counters,
];

/// The GPU twin of `confine`, one thread per particle (every particle is an upper bound
/// on the boundary ones).
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "confine.wgsl", BINDINGS)
}
