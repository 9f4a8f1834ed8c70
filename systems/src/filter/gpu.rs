use sluice_engine::gpu::{Binding, GpuContext, Kernel, WORKGROUP, download, resolve, storage};
use sluice_engine::{Field, SimState};

/// What `shaders/filter.wgsl` binds, binding i at index i; `store` binds the first four.
pub const BINDINGS: &[Binding] = &[
    Binding::Grid,
    Binding::Column(Field::CellBegin),
    Binding::Own("filtered"),
    Binding::Column(Field::Density),
    Binding::Params,
    Binding::Column(Field::Position),
    Binding::Column(Field::CellKey),
    Binding::Column(Field::Pressure),
];

/// Bindings of the `store` pass: the first ones of `BINDINGS`.
const STORE: usize = 4;

/// The GPU twin of `filter`: `shaders/filter.wgsl`, one thread per fluid particle, in two
/// passes (gather into a scratch column, then store into the densities).
pub struct FilterGpu {
    gather: Kernel,
    store: Kernel,
    /// The filtered densities between the passes; kept while the particles fit.
    scratch: Option<wgpu::Buffer>,
}

impl FilterGpu {
    pub fn new(gpu: &GpuContext) -> FilterGpu {
        FilterGpu {
            gather: Kernel::entry(gpu, "filter.wgsl", "gather"),
            store: Kernel::entry(gpu, "filter.wgsl", "store"),
            scratch: None,
        }
    }

    /// Filters the densities of the fluid among `n` particles and updates their
    /// pressures, with the columns of `BINDINGS` (in its order: cell_begin, rho, pos,
    /// key, press). The fluid's range comes from `cell_begin` on the GPU; the other
    /// entries of rho and press are left as they are.
    pub fn dispatch(&mut self, gpu: &GpuContext, n: usize, columns: [&wgpu::Buffer; 5]) {
        let bytes = (4 * n as u64).max(4);
        if self.scratch.as_ref().is_none_or(|b| b.size() < bytes) {
            self.scratch = Some(storage(gpu, "filtered density", &vec![0f32; n]));
        }
        let scratch = self.scratch.as_ref().expect("allocated above");
        let bound = resolve(gpu, BINDINGS, &columns, |_| {
            scratch.as_entire_buffer_binding()
        });
        // Every particle is an upper bound on the fluid ones.
        let groups = (n as u32).div_ceil(WORKGROUP).max(1);
        self.gather.dispatch_ranges(gpu, &bound, groups);
        self.store.dispatch_ranges(gpu, &bound[..STORE], groups);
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
        self.dispatch(gpu, n, [&cell_begin, &rho, &pos, &key, &press]);
        (download(gpu, &rho, n), download(gpu, &press, n))
    }
}
