use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots};

/// `Step` in `shaders/correct.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Step {
    xsph: u32,
    _pad: [u32; 3],
}

/// The structs above as `shaders/correct.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[sluice_engine::layout!("Step", Step { xsph })];

/// What `shaders/correct.wgsl` binds, binding i at index i; dt is the first word of the
/// time-step column `reduce` wrote, and `vel_move` a placeholder without XSPH.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, uniform("step", "Step"), read(CellBegin), read(TimeStep),
    read(Acceleration), read(DensityRate), read(MoveVelocity), read(PositionPrev),
    read(VelocityPrev), read(DensityPrev), write(Position), write(Velocity), write(Density),
    write(Pressure)
};

/// The GPU twin of `correct`: `shaders/correct.wgsl`, one thread per particle.
pub struct CorrectGpu {
    kernel: Kernel,
    /// `Step` without (slot 0) and with (slot 1) XSPH, written once.
    steps: Slots<Step>,
}

impl CorrectGpu {
    pub fn new(gpu: &GpuContext) -> CorrectGpu {
        let step = |xsph| Step { xsph, _pad: [0; 3] };
        CorrectGpu {
            kernel: Kernel::new(gpu, "correct.wgsl", BINDINGS),
            steps: Slots::of(gpu, "step", &[step(0), step(1)]),
        }
    }

    /// Dispatches over the `n` particles with the columns of `g`.
    pub fn dispatch(&self, g: &GpuColumns, n: usize, xsph: bool) {
        self.kernel.dispatch_over(g, n as u32, |b| match b {
            Binding::Uniform(..) => Some(self.steps.binding(xsph as usize)),
            Binding::Read(Field::MoveVelocity) if !xsph => Some(g.ctx.placeholder()),
            _ => None,
        });
    }
}
