use sluice_engine::gpu::{Binding, Constant, GpuContext, Kernel};

use super::{AXIS, CLOSING, FIRST_LAYER, REACH};

/// What `shaders/deflect.wgsl` binds, binding i at index i. The fluid's range comes
/// from `cell_begin` on the GPU; `deflection` is the full column, the fluid's entries
/// written.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, read(Position), read(Velocity), read(GhostOffset), read(CellKey),
    read(CellBegin), write(Deflection)
};

/// The CPU twin's thresholds, as `shaders/deflect.wgsl` writes them.
pub const CONSTANTS: &[Constant] = &[
    Constant::F32("REACH", &[REACH]),
    Constant::F32("FIRST_LAYER", &[FIRST_LAYER]),
    Constant::F32("CLOSING", &[CLOSING]),
    Constant::F32("AXIS", &[AXIS]),
];

/// The GPU twin of `deflect`, one thread per particle (every particle is an upper bound
/// on the fluid ones).
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "deflect.wgsl", BINDINGS)
}
