use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuContext, Kernel, Slots, WORKGROUP, resolve, storage};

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

/// What `shaders/integrate.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Own("step"),
    Binding::Column(Field::CellBegin),
    Binding::Column(Field::TimeStep),
    Binding::Column(Field::Acceleration),
    Binding::Column(Field::DensityRate),
    Binding::Column(Field::MoveVelocity),
    Binding::Column(Field::Position),
    Binding::Column(Field::Velocity),
    Binding::Column(Field::VelocityPrev),
    Binding::Column(Field::Density),
    Binding::Column(Field::DensityPrev),
    Binding::Column(Field::Pressure),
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
        let columns = columns.map(|c| c.unwrap_or(&self.unused));
        let bound = resolve(gpu, BINDINGS, &columns, |_| self.steps.binding(slot));
        self.kernel
            .dispatch_ranges(gpu, &bound, (n as u32).div_ceil(WORKGROUP).max(1));
    }
}
