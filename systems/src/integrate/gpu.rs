use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{GpuContext, Kernel, Slots, WORKGROUP, storage};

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
    /// `Step` for each (euler, xsph), slot `euler + 2 xsph`, written once.
    steps: Slots<Step>,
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
        let steps = Slots::new(gpu, "step", 4);
        for slot in 0..4 {
            let step = Step {
                euler: (slot & 1) as u32,
                xsph: (slot >> 1) as u32,
                _pad: [0; 2],
            };
            steps.set(gpu, slot, &step);
        }
        IntegrateGpu {
            kernel: Kernel::new(gpu, "integrate.wgsl"),
            unused: storage(gpu, "unused", &[0u32; 4]),
            steps,
        }
    }

    /// Dispatches over the `n` particles with `columns` in `BINDINGS` order (`None` for
    /// `MoveVelocity` without XSPH); `euler` for the Verlet scheme's Euler step.
    pub fn dispatch(
        &self,
        gpu: &GpuContext,
        n: usize,
        euler: bool,
        columns: [Option<&wgpu::Buffer>; 11],
    ) {
        let slot = euler as usize + 2 * columns[4].is_some() as usize;
        let mut bound = vec![
            (0, gpu.uniforms.params().as_entire_buffer_binding()),
            (1, gpu.uniforms.grid().as_entire_buffer_binding()),
            (2, self.steps.binding(slot)),
        ];
        bound.extend(
            columns
                .iter()
                .zip(3..)
                .map(|(c, i)| (i, c.unwrap_or(&self.unused).as_entire_buffer_binding())),
        );
        self.kernel
            .dispatch_ranges(gpu, &bound, (n as u32).div_ceil(WORKGROUP).max(1));
    }
}
