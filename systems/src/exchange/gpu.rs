use bytemuck::{Pod, Zeroable};
use sluice_engine::decompose::Decomposition;
use sluice_engine::gpu::{Binding, GpuContext, Slots};

use crate::pick::Picker;

/// `Band` in `shaders/exchange.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Band {
    axis: u32,
    low: u32,
    high: u32,
    _pad: u32,
    below: f32,
    above: f32,
    _pad1: [f32; 2],
}

/// The structs above as `shaders/exchange.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[sluice_engine::layout!(
    "Band",
    Band {
        axis,
        low,
        high,
        below,
        above
    }
)];

impl Band {
    /// The bands `Decomposition::halo_out` tests for `rank`, its sums made here as
    /// that loop makes them, so both twins compare against the same `f32`s.
    pub fn of(d: &Decomposition, rank: usize) -> Band {
        let s = &d.slabs[rank];
        let w = d.halo_width;
        Band {
            axis: d.axis as u32,
            low: u32::from(rank > 0),
            high: u32::from(rank + 1 < d.slabs.len()),
            _pad: 0,
            below: s.bounds.0 + w,
            above: s.bounds.1 - w,
            _pad1: [0.0; 2],
        }
    }
}

/// What `shaders/exchange.wgsl` binds: the bands and the columns `classify` reads,
/// then the picking passes' buffers.
pub const BINDINGS: &[Binding] =
    crate::pick::picking_bindings! { uniform("band", "Band"), read(Position), read(Kind) };

/// The GPU twin of `exchange`: the bands picked on the GPU, and only their particles
/// downloaded.
pub struct ExchangeGpu {
    pub picker: Picker,
    pub band: Slots<Band>,
}

impl ExchangeGpu {
    pub fn new(gpu: &GpuContext) -> ExchangeGpu {
        ExchangeGpu {
            picker: Picker::new(gpu, "exchange.wgsl", BINDINGS),
            band: Slots::new(gpu, "band", 1),
        }
    }
}
