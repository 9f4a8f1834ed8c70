use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuContext, Kernel, WORKGROUP, resolve};

/// The GPU twin of `exclude`: `shaders/exclude.wgsl`, one thread per particle.
pub struct ExcludeGpu {
    kernel: Kernel,
}

/// What `shaders/exclude.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Column(Field::CellBegin),
    Binding::Column(Field::Position),
    Binding::Column(Field::Velocity),
    Binding::Column(Field::Density),
    Binding::Column(Field::Kind),
    Binding::Counters,
];

impl ExcludeGpu {
    pub fn new(gpu: &GpuContext) -> ExcludeGpu {
        ExcludeGpu {
            kernel: Kernel::new(gpu, "exclude.wgsl"),
        }
    }

    /// Marks on the GPU and adds the counts to `counters`.
    pub fn dispatch(
        &self,
        gpu: &GpuContext,
        n: usize,
        columns: [&wgpu::Buffer; 5],
        counters: &wgpu::Buffer,
    ) {
        let bound = resolve(gpu, BINDINGS, &columns, |_| {
            counters.as_entire_buffer_binding()
        });
        self.kernel
            .dispatch_ranges(gpu, &bound, (n as u32).div_ceil(WORKGROUP).max(1));
    }
}
