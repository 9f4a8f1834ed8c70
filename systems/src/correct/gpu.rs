use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots};

/// `Step` in `shaders/correct.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Step {
    xsph: u32,
    deflection: u32,
    _pad: [u32; 2],
}

/// The structs above as `shaders/correct.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] =
    &[sluice_engine::layout!("Step", Step { xsph, deflection })];

/// What `shaders/correct.wgsl` binds, binding i at index i; dt is the first word of the
/// time-step column `reduce` wrote, `vel_move` a placeholder without XSPH and
/// `deflection` one without the no-penetration correction.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, uniform("step", "Step"), read(CellBegin), read(TimeStep),
    read(Acceleration), read(DensityRate), read(MoveVelocity), read(Deflection),
    read(PositionPrev),
    read(VelocityPrev), read(DensityPrev), write(Position), write(Velocity), write(Density),
    write(Pressure)
};

/// The GPU twin of `correct`: `shaders/correct.wgsl`, one thread per particle.
pub struct CorrectGpu {
    kernel: Kernel,
    /// `Step` for each (xsph, deflection), slot `xsph + 2 deflection`, written once.
    steps: Slots<Step>,
}

impl CorrectGpu {
    pub fn new(gpu: &GpuContext) -> CorrectGpu {
        let step = |slot: u32| Step {
            xsph: slot & 1,
            deflection: slot >> 1,
            _pad: [0; 2],
        };
        CorrectGpu {
            kernel: Kernel::new(gpu, "correct.wgsl", BINDINGS),
            steps: Slots::of(gpu, "step", &[step(0), step(1), step(2), step(3)]),
        }
    }

    /// Dispatches over the `n` particles with the columns of `g`.
    pub fn dispatch(&self, g: &GpuColumns, n: usize, xsph: bool, deflection: bool) {
        let slot = xsph as usize + 2 * deflection as usize;
        self.kernel.dispatch_over(g, n as u32, |b| match b {
            Binding::Uniform(..) => Some(self.steps.binding(slot)),
            Binding::Read(Field::MoveVelocity) if !xsph => Some(g.ctx.placeholder()),
            Binding::Read(Field::Deflection) if !deflection => Some(g.ctx.placeholder()),
            _ => None,
        });
    }
}
