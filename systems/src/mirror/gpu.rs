use sluice_engine::gpu::{Binding, Constant, GpuContext, Kernel};

use super::{DET_MIN, SPARSE};

/// What `shaders/mirror.wgsl` binds, binding i at index i. The boundary's range comes
/// from `cell_begin` on the GPU; rho, press and drho are full columns: the fluid's
/// densities are read, the boundary's entries written.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, read(Position), read(GhostOffset), read(CellBegin), write(Density),
    write(Pressure), write(DensityRate)
};

/// The CPU twin's thresholds, as `shaders/mirror.wgsl` writes them.
pub const CONSTANTS: &[Constant] = &[
    Constant::F32("DET_MIN", &[DET_MIN]),
    Constant::F32("SPARSE", &[SPARSE]),
];

/// The GPU twin of `mirror`, one thread per particle (every particle is an upper bound
/// on the boundary ones).
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "mirror.wgsl", BINDINGS)
}
