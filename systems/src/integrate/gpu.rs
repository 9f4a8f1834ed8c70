use bytemuck::{Pod, Zeroable};
use sluice_engine::gpu::{GpuContext, Kernel, storage, uniform};
use sluice_engine::{Field, View};

/// `Step` in `shaders/integrate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Step {
    euler: u32,
    xsph: u32,
    _pad: [u32; 2],
}

/// The GPU twin of `integrate`: `shaders/integrate.wgsl`, one thread per particle.
pub struct IntegrateGpu {
    kernel: Kernel,
    /// Bound in place of `vel_move` when XSPH is off.
    unused: wgpu::Buffer,
}

/// The shader's binding order of the columns after the uniforms.
pub const BINDINGS: [Field; 11] = [
    Field::CellBegin,
    Field::TimeStep,
    Field::Acceleration,
    Field::DensityRate,
    Field::MoveVelocity,
    Field::Position,
    Field::Velocity,
    Field::VelocityPrev,
    Field::Density,
    Field::DensityPrev,
    Field::Pressure,
];

impl IntegrateGpu {
    pub fn new(gpu: &GpuContext) -> IntegrateGpu {
        IntegrateGpu {
            kernel: Kernel::new(gpu, "integrate.wgsl"),
            unused: storage(gpu, "unused", &[0u32; 4]),
        }
    }

    /// Dispatches over every particle with `columns` in `BINDINGS` order (`None` for
    /// `MoveVelocity` without XSPH).
    pub fn dispatch(&self, gpu: &GpuContext, v: &View, columns: [Option<&wgpu::Buffer>; 11]) {
        let step = Step {
            euler: v.is_euler_step() as u32,
            xsph: columns[4].is_some() as u32,
            _pad: [0; 2],
        };
        let params = uniform(gpu, "params", v.params);
        let grid = uniform(gpu, "grid", &v.grid.uniform(v.len as u32));
        let step = uniform(gpu, "step", &step);
        let mut buffers: Vec<&wgpu::Buffer> = vec![&params, &grid, &step];
        buffers.extend(columns.iter().map(|c| c.unwrap_or(&self.unused)));
        self.kernel.dispatch(gpu, &buffers, v.len as u32);
    }
}
