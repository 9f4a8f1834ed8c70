use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots};

use super::{DiffusionRule, Part};
use crate::link::CutLayers;

/// `Sweep` in `shaders/interact.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Sweep {
    xsph: u32,
    /// `DiffusionRule::bits`: 0 without density diffusion.
    diffusion: u32,
    /// The halo: particles whose index before the sort (`order`) is at least this are
    /// another rank's, left without rates or pairs (`Scope::halo`); `NO_HALO` in one
    /// process.
    halo_from: u32,
    /// `Part::bits`: 0 every fluid particle, 1 the interior, 2 the cut layers.
    part: u32,
    /// `CutLayers`: the axis, and the planes below `below` and from `above` on.
    axis: u32,
    below: u32,
    above: u32,
    _pad: u32,
}

/// The structs above as `shaders/interact.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[sluice_engine::layout!(
    "Sweep",
    Sweep {
        xsph,
        diffusion,
        halo_from,
        part,
        axis,
        below,
        above
    }
)];

/// `Sweep::halo_from` where there is no halo.
pub const NO_HALO: u32 = u32::MAX;

/// What the twins of `interact` and `confine` bind as `halo_order`: the `order` column on
/// a rank (`halo_from` given), else a placeholder they never read.
pub fn halo_order(g: &GpuColumns, halo_from: Option<u32>) -> wgpu::BufferBinding<'_> {
    match halo_from {
        Some(_) => g.buffer(Field::Order).as_entire_buffer_binding(),
        None => g.ctx.placeholder(),
    }
}

/// What `shaders/interact.wgsl` binds, binding i at index i: the system's columns in
/// its declaration order (reads, then writes), `vel_move` a placeholder without XSPH.
/// The fluid's range comes from `cell_begin` on the GPU; the outputs are full columns,
/// of which only the fluid's entries are written; the pairs are added to the counters.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, uniform("sweep", "Sweep"), read(Position), read(Velocity), read(Density),
    read(Pressure), read(CellKey), read(CellBegin), buffer("halo_order", "u32", Read),
    write(Acceleration), write(DensityRate), write(ViscMax), write(MoveVelocity), Counters
};

/// The GPU twin of `interact`: `shaders/interact.wgsl`, one thread per particle (every
/// particle is an upper bound on the fluid ones).
pub struct InteractGpu {
    kernel: Kernel,
    /// `Sweep` without and with XSPH, written when it changes (the halo's bound does,
    /// on a rank).
    sweeps: Slots<Sweep>,
    diffusion: u32,
}

impl InteractGpu {
    /// The kernel with density diffusion by `rule` (None: without).
    pub fn with_diffusion(gpu: &GpuContext, rule: Option<DiffusionRule>) -> InteractGpu {
        InteractGpu {
            kernel: Kernel::new(gpu, "interact.wgsl", BINDINGS),
            sweeps: Slots::new(gpu, "sweep", 2),
            diffusion: DiffusionRule::bits(rule),
        }
    }

    /// Dispatches over the `n` particles with the columns and counters of `g`; on one
    /// rank of a distributed run `halo_from` is its owned count (`Link::owned`), and
    /// `halo_order` is the `order` column that tells the halo by it (the system declares
    /// it there); in one process a placeholder. `part`: the part of a split
    /// interaction this sweep computes, and the layers it tells them by (None: all).
    pub fn dispatch(
        &self,
        g: &GpuColumns,
        n: usize,
        xsph: bool,
        halo_from: Option<u32>,
        part: Option<(Part, CutLayers)>,
    ) {
        let (part, layers) = part.unwrap_or((Part::All, CutLayers::NONE));
        let sweep = Sweep {
            xsph: xsph as u32,
            diffusion: self.diffusion,
            halo_from: halo_from.unwrap_or(NO_HALO),
            part: part.bits(),
            axis: layers.axis as u32,
            below: layers.below,
            above: layers.above,
            _pad: 0,
        };
        self.sweeps.set(&g.ctx, xsph as usize, &sweep);
        self.kernel.dispatch_over(g, n as u32, |b| match b {
            Binding::Uniform(..) => Some(self.sweeps.binding(xsph as usize)),
            Binding::Write(Field::MoveVelocity) if !xsph => Some(g.ctx.write_placeholder()),
            Binding::Buffer(..) => Some(halo_order(g, halo_from)),
            _ => None,
        });
    }
}
