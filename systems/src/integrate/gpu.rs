use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots};

/// `Step` in `shaders/integrate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Step {
    euler: u32,
    xsph: u32,
    deflection: u32,
    _pad: u32,
}

/// The structs above as `shaders/integrate.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[sluice_engine::layout!(
    "Step",
    Step {
        euler,
        xsph,
        deflection
    }
)];

/// What `shaders/integrate.wgsl` binds, binding i at index i; dt is the first word of
/// the time-step column `reduce` wrote, `vel_move` a placeholder without XSPH and
/// `deflection` one without the no-penetration correction.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, uniform("step", "Step"), read(CellBegin), read(TimeStep),
    read(Acceleration), read(DensityRate), read(MoveVelocity), read(Deflection), write(Position),
    write(Velocity), write(VelocityPrev), write(Density), write(DensityPrev),
    write(Pressure)
};

/// The GPU twin of `integrate`: `shaders/integrate.wgsl`, one thread per particle.
pub struct IntegrateGpu {
    kernel: Kernel,
    /// `Step` for each (euler, xsph, deflection), slot `euler + 2 xsph + 4 deflection`,
    /// written once.
    steps: Slots<Step>,
}

impl IntegrateGpu {
    pub fn new(gpu: &GpuContext) -> IntegrateGpu {
        let step = |slot: u32| Step {
            euler: slot & 1,
            xsph: (slot >> 1) & 1,
            deflection: slot >> 2,
            _pad: 0,
        };
        let steps: Vec<Step> = (0..8).map(step).collect();
        IntegrateGpu {
            kernel: Kernel::new(gpu, "integrate.wgsl", BINDINGS),
            steps: Slots::of(gpu, "step", &steps),
        }
    }

    /// Dispatches over the `n` particles with the columns of `g`; `euler` for the
    /// Verlet scheme's Euler step.
    pub fn dispatch(&self, g: &GpuColumns, n: usize, euler: bool, xsph: bool, deflection: bool) {
        let slot = euler as usize + 2 * xsph as usize + 4 * deflection as usize;
        self.kernel.dispatch_over(g, n as u32, |b| match b {
            Binding::Uniform(..) => Some(self.steps.binding(slot)),
            Binding::Read(Field::MoveVelocity) if !xsph => Some(g.ctx.placeholder()),
            Binding::Read(Field::Deflection) if !deflection => Some(g.ctx.placeholder()),
            _ => None,
        });
    }
}
