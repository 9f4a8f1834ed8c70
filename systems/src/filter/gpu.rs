use sluice_engine::gpu::{Access, Binding, GpuColumns, GpuContext, Kernel, download, storage};
use sluice_engine::{Field, SimState};

/// What `shaders/filter.wgsl` binds, binding i at index i; each pass binds those it
/// uses. `filtered` is the scratch column between the passes, full length, of which only
/// the fluid's entries are written and read; no thread reads pressure, so the first pass
/// writes it in place.
pub const BINDINGS: &[Binding] = &[
    Binding::Grid,
    Binding::Read(Field::CellBegin),
    Binding::Buffer("filtered", "f32", Access::ReadWrite),
    Binding::Write(Field::Density),
    Binding::Params,
    Binding::Read(Field::Position),
    Binding::Read(Field::CellKey),
    Binding::Write(Field::Pressure),
];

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

    /// Uploads the state's columns, filters and downloads the whole density and pressure
    /// columns: the GPU twin alone, for parity tests.
    pub fn densities(&mut self, gpu: &GpuContext, s: &SimState) -> (Vec<f32>, Vec<f32>) {
        let p = &s.particles;
        let n = p.len();
        let pos = storage(gpu, "pos", &p.pos);
        let rho = storage(gpu, "rho", &p.rho);
        let key = storage(gpu, "key", &p.key);
        let cell_begin = storage(gpu, "cell_begin", &s.cell_begin);
        let press = storage(gpu, "press", &p.press);
        gpu.set_params(&s.params);
        gpu.set_grid(&s.grid.uniform(n as u32));
        let scratch = scratch(&mut self.scratch, gpu, n).as_entire_buffer_binding();
        let bind = |b: Binding| match b.field() {
            Some(f) => match f {
                Field::CellBegin => &cell_begin,
                Field::Density => &rho,
                Field::Position => &pos,
                Field::CellKey => &key,
                _ => &press,
            }
            .as_entire_buffer_binding(),
            None => scratch.clone(),
        };
        self.gather.dispatch(gpu, n as u32, bind);
        self.store.dispatch(gpu, n as u32, bind);
        (download(gpu, &rho, n), download(gpu, &press, n))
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
