use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots};

use super::DiffusionRule;

/// `Sweep` in `shaders/interact.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Sweep {
    xsph: u32,
    /// `DiffusionRule::bits`: 0 without density diffusion.
    diffusion: u32,
    _pad: [u32; 2],
}

/// What `shaders/interact.wgsl` binds, binding i at index i: the system's columns in
/// its declaration order (reads, then writes), `vel_move` a placeholder without XSPH.
/// The fluid's range comes from `cell_begin` on the GPU; the outputs are full columns,
/// of which only the fluid's entries are written; the pairs are added to the counters.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, uniform("sweep", "Sweep"), read(Position), read(Velocity), read(Density),
    read(Pressure), read(CellKey), read(CellBegin), write(Acceleration), write(DensityRate),
    write(ViscMax), write(MoveVelocity), Counters
};

/// The GPU twin of `interact`: `shaders/interact.wgsl`, one thread per particle (every
/// particle is an upper bound on the fluid ones).
pub struct InteractGpu {
    kernel: Kernel,
    /// `Sweep` without and with XSPH, written once.
    sweeps: Slots<Sweep>,
}

impl InteractGpu {
    /// The kernel with density diffusion by `rule` (None: without).
    pub fn with_diffusion(gpu: &GpuContext, rule: Option<DiffusionRule>) -> InteractGpu {
        let sweep = |xsph| Sweep {
            xsph,
            diffusion: DiffusionRule::bits(rule),
            _pad: [0; 2],
        };
        InteractGpu {
            kernel: Kernel::new(gpu, "interact.wgsl", BINDINGS),
            sweeps: Slots::of(gpu, "sweep", &[sweep(0), sweep(1)]),
        }
    }

    /// Dispatches over the `n` particles with the columns and counters of `g`.
    pub fn dispatch(&self, g: &GpuColumns, n: usize, xsph: bool) {
        self.kernel.dispatch_over(g, n as u32, |b| match b {
            Binding::Uniform(..) => Some(self.sweeps.binding(xsph as usize)),
            Binding::Write(Field::MoveVelocity) if !xsph => Some(g.ctx.placeholder()),
            _ => None,
        });
    }
}
