use sluice_engine::gpu::{GpuContext, Kernel, uniform};
use sluice_engine::{Field, View};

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
        v: &View,
        columns: [&wgpu::Buffer; 5],
        counters: &wgpu::Buffer,
    ) {
        let n = v.len as u32;
        let params = uniform(gpu, "params", v.params);
        let grid = uniform(gpu, "grid", &v.grid.uniform(n));
        let mut buffers: Vec<&wgpu::Buffer> = vec![&params, &grid];
        buffers.extend(columns);
        buffers.push(counters);
        self.kernel.dispatch(gpu, &buffers, n);
    }
}
