use sluice_engine::gpu::{Binding, GpuContext, Kernel};

/// What `shaders/exclude.wgsl` binds, binding i at index i; the counts of what it marks
/// are added to the counters.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, read(CellBegin), read(Position), read(Velocity), read(Density),
    write(Kind), Counters
};

/// The GPU twin of `exclude`, one thread per particle.
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "exclude.wgsl", BINDINGS)
}
