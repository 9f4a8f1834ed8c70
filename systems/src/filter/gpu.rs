use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, storage};

/// What `shaders/filter.wgsl` binds, binding i at index i; each pass binds those it
/// uses. `filtered` is the scratch column between the passes, full length, of which only
/// the fluid's entries are written and read; no thread reads pressure, so the first pass
/// writes it in place.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Grid, read(CellBegin), buffer("filtered", "f32", ReadWrite), write(Density), Params,
    read(Position), read(CellKey), write(Pressure)
};

/// The GPU twin of `filter`: `shaders/filter.wgsl`, one thread per particle (every
/// particle is an upper bound on the fluid ones), in two passes (gather into a scratch
/// column, then store into the densities).
pub struct FilterGpu {
    gather: Kernel,
    store: Kernel,
    /// The filtered densities between the passes; kept while the particles fit.
    scratch: Option<wgpu::Buffer>,
}

impl FilterGpu {
    pub fn new(gpu: &GpuContext) -> FilterGpu {
        FilterGpu {
            gather: Kernel::entry(gpu, "filter.wgsl", "gather", BINDINGS),
            store: Kernel::entry(gpu, "filter.wgsl", "store", BINDINGS),
            scratch: None,
        }
    }

    /// Filters the densities of the fluid among `n` particles and updates their
    /// pressures, with the columns of `g`; the other entries of rho and press are left
    /// as they are.
    pub fn dispatch(&mut self, g: &GpuColumns, n: usize) {
        let scratch = scratch(&mut self.scratch, &g.ctx, n).as_entire_buffer_binding();
        let own = |b| matches!(b, Binding::Buffer(..)).then(|| scratch.clone());
        self.gather.dispatch_over(g, n as u32, own);
        self.store.dispatch_over(g, n as u32, own);
    }
}

/// The scratch column in `held`, for `n` particles.
fn scratch<'a>(held: &'a mut Option<wgpu::Buffer>, gpu: &GpuContext, n: usize) -> &'a wgpu::Buffer {
    let bytes = (4 * n as u64).max(4);
    if held.as_ref().is_none_or(|b| b.size() < bytes) {
        *held = Some(storage(gpu, "filtered density", &vec![0f32; n]));
    }
    held.as_ref().expect("allocated above")
}
