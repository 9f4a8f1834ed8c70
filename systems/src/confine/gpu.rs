use bytemuck::{Pod, Zeroable};
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots};

use crate::interact::{NO_HALO, halo_order};

/// `Halo` in `shaders/confine.wgsl`: `interact`'s `Sweep::halo_from`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Halo {
    halo_from: u32,
    _pad: [u32; 3],
}

/// The structs above as `shaders/confine.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] =
    &[sluice_engine::layout!("Halo", Halo { halo_from })];

/// What `shaders/confine.wgsl` binds, binding i at index i: the system's columns less
/// the density, which the continuity of a boundary particle does not use. The
/// boundary's range comes from `cell_begin` on the GPU; the pairs are added to the
/// counters. Outputs are full columns, of which only the boundary's entries are written.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, uniform("halo", "Halo"), read(Position), read(Velocity), read(CellKey),
    read(CellBegin), buffer("halo_order", "u32", Read), write(DensityRate), Counters
};

/// The GPU twin of `confine`, one thread per particle (every particle is an upper bound
/// on the boundary ones).
pub struct ConfineGpu {
    kernel: Kernel,
    halo: Slots<Halo>,
}

impl ConfineGpu {
    pub fn new(gpu: &GpuContext) -> ConfineGpu {
        ConfineGpu {
            kernel: Kernel::new(gpu, "confine.wgsl", BINDINGS),
            halo: Slots::new(gpu, "halo", 1),
        }
    }

    /// Dispatches over the `n` particles; `halo_from` as for `InteractGpu::dispatch`.
    pub fn dispatch(&self, g: &GpuColumns, n: usize, halo_from: Option<u32>) {
        let halo = Halo {
            halo_from: halo_from.unwrap_or(NO_HALO),
            _pad: [0; 3],
        };
        self.halo.set(&g.ctx, 0, &halo);
        self.kernel.dispatch_over(g, n as u32, |b| match b {
            Binding::Uniform(..) => Some(self.halo.binding(0)),
            Binding::Buffer(..) => Some(halo_order(g, halo_from)),
            _ => None,
        });
    }
}
