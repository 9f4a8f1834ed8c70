use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuContext, Kernel, Slots, WORKGROUP, resolve, storage};

/// `Step` in `shaders/correct.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Step {
    xsph: u32,
    _pad: [u32; 3],
}

/// The GPU twin of `correct`: `shaders/correct.wgsl`, one thread per particle.
pub struct CorrectGpu {
    kernel: Kernel,
    /// Bound in place of `vel_move` when XSPH is off.
    unused: wgpu::Buffer,
    /// `Step` without (slot 0) and with (slot 1) XSPH, written once.
    steps: Slots<Step>,
}

/// What `shaders/correct.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Own("step"),
    Binding::Column(Field::CellBegin),
    Binding::Column(Field::TimeStep),
    Binding::Column(Field::Acceleration),
    Binding::Column(Field::DensityRate),
    Binding::Column(Field::MoveVelocity),
    Binding::Column(Field::PositionPrev),
    Binding::Column(Field::VelocityPrev),
    Binding::Column(Field::DensityPrev),
    Binding::Column(Field::Position),
    Binding::Column(Field::Velocity),
    Binding::Column(Field::Density),
    Binding::Column(Field::Pressure),
];

impl CorrectGpu {
    pub fn new(gpu: &GpuContext) -> CorrectGpu {
        let steps = Slots::new(gpu, "step", 2);
        for slot in 0..2 {
            let step = Step {
                xsph: slot as u32,
                _pad: [0; 3],
            };
            steps.set(gpu, slot, &step);
        }
        CorrectGpu {
            kernel: Kernel::new(gpu, "correct.wgsl"),
            unused: storage(gpu, "unused", &[0u32; 4]),
            steps,
        }
    }

    /// Dispatches over the `n` particles with `columns` in `BINDINGS` order (`None` for
    /// `MoveVelocity` without XSPH).
    pub fn dispatch(&self, gpu: &GpuContext, n: usize, columns: [Option<&wgpu::Buffer>; 12]) {
        let slot = columns[4].is_some() as usize;
        let columns = columns.map(|c| c.unwrap_or(&self.unused));
        let bound = resolve(gpu, BINDINGS, &columns, |_| self.steps.binding(slot));
        self.kernel
            .dispatch_ranges(gpu, &bound, (n as u32).div_ceil(WORKGROUP).max(1));
    }
}
