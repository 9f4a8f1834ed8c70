use bytemuck::{Pod, Zeroable};
use sluice_engine::decompose::Decomposition;
use sluice_engine::gpu::{Binding, GpuContext, Slots};

use crate::pick::Picker;

/// `Slab` in `shaders/migrate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Slab {
    axis: u32,
    owned: u32,
    low: u32,
    high: u32,
    lower: f32,
    upper: f32,
    _pad: [f32; 2],
}

/// The structs above as `shaders/migrate.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[sluice_engine::layout!(
    "Slab",
    Slab {
        axis,
        owned,
        low,
        high,
        lower,
        upper
    }
)];

impl Slab {
    /// `rank`'s slab as `Decomposition::owner` tells it from the others: a particle
    /// under its lower bound is a lower rank's, one at or over the next slab's lower
    /// bound a higher rank's. `owned`: the particles it held before the halo came.
    pub fn of(d: &Decomposition, rank: usize, owned: usize) -> Slab {
        let high = rank + 1 < d.slabs.len();
        Slab {
            axis: d.axis as u32,
            owned: owned as u32,
            low: u32::from(rank > 0),
            high: u32::from(high),
            lower: d.slabs[rank].bounds.0,
            upper: if high {
                d.slabs[rank + 1].bounds.0
            } else {
                0.0
            },
            _pad: [0.0; 2],
        }
    }
}

/// What `shaders/migrate.wgsl` binds: the slab and the columns `classify` reads (the
/// live count from `cell_begin`), then the picking passes' buffers.
pub const BINDINGS: &[Binding] = crate::pick::picking_bindings! {
    Grid, uniform("slab", "Slab"), read(Position), read(Kind), read(Order), read(CellBegin)
};

/// The GPU twin of `migrate`: the particles that stay compacted on the GPU, and only
/// the leavers downloaded.
pub struct MigrateGpu {
    pub picker: Picker,
    pub slab: Slots<Slab>,
}

impl MigrateGpu {
    pub fn new(gpu: &GpuContext) -> MigrateGpu {
        MigrateGpu {
            picker: Picker::new(gpu, "migrate.wgsl", BINDINGS),
            slab: Slots::new(gpu, "slab", 1),
        }
    }
}
