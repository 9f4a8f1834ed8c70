use sluice_engine::Field;
use sluice_engine::gpu::{GpuContext, Kernel};

/// The GPU twin of `exclude`: `shaders/exclude.wgsl`, one thread per particle.
pub struct ExcludeGpu {
    kernel: Kernel,
}

/// The columns after the uniforms, in the shader's binding order.
pub const BINDINGS: [Field; 5] = [
    Field::CellBegin,
    Field::Position,
    Field::Velocity,
    Field::Density,
    Field::Kind,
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
        let mut buffers: Vec<&wgpu::Buffer> = vec![gpu.uniforms.params(), gpu.uniforms.grid()];
        buffers.extend(columns);
        buffers.push(counters);
        self.kernel.dispatch(gpu, &buffers, n as u32);
    }
}
