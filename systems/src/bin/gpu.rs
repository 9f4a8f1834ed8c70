use sluice_engine::gpu::{Binding, GpuContext, Kernel};

/// What `shaders/bin.wgsl` binds, binding i at index i: its twin is this kernel, one
/// thread per particle.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Grid, read(Position), read(Kind), write(CellKey)
};

/// The GPU twin of `bin`.
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "bin.wgsl", BINDINGS)
}
