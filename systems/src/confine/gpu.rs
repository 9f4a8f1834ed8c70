use sluice_engine::gpu::{Binding, GpuContext, Kernel};

/// What `shaders/confine.wgsl` binds, binding i at index i: the system's columns less
/// the density, which the continuity of a boundary particle does not use. The
/// boundary's range comes from `cell_begin` on the GPU; the pairs are added to the
/// counters. Outputs are full columns, of which only the boundary's entries are written.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, read(Position), read(Velocity), read(CellKey), read(CellBegin),
    write(DensityRate), Counters
};

/// The GPU twin of `confine`, one thread per particle (every particle is an upper bound
/// on the boundary ones).
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "confine.wgsl", BINDINGS)
}
