use sluice_engine::gpu::{
    Binding, GpuContext, Kernel, StepCounters, WORKGROUP, download, resolve, storage,
};
use sluice_engine::{Field, SimState};

/// What the GPU's boundary continuity computed, as host columns (full length).
pub struct BoundaryRates {
    pub drho: Vec<f32>,
    pub visc_max: Vec<f32>,
    pub pairs: u64,
}

/// What `shaders/confine.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Column(Field::Position),
    Binding::Column(Field::Velocity),
    Binding::Column(Field::CellKey),
    Binding::Column(Field::CellBegin),
    Binding::Column(Field::DensityRate),
    Binding::Column(Field::ViscMax),
    Binding::Counters,
];

/// The GPU twin of `confine`: `shaders/confine.wgsl`, one thread per boundary particle.
pub struct ConfineGpu {
    kernel: Kernel,
}

impl ConfineGpu {
    pub fn new(gpu: &GpuContext) -> ConfineGpu {
        ConfineGpu {
            kernel: Kernel::new(gpu, "confine.wgsl"),
        }
    }

    /// Dispatches over the `n` particles' boundary ones with its columns in `columns`, in
    /// the system's declaration order less the density, which the continuity of a
    /// boundary particle does not use: pos, vel, key, cell_begin, drho, visc_max. The
    /// boundary's range comes from `cell_begin` on the GPU; the pairs are added to
    /// `counters`.
    pub fn dispatch(
        &self,
        gpu: &GpuContext,
        n: usize,
        columns: [&wgpu::Buffer; 6],
        counters: &wgpu::Buffer,
    ) {
        let bound = resolve(gpu, BINDINGS, &columns, |_| {
            counters.as_entire_buffer_binding()
        });
        // Every particle is an upper bound on the boundary ones.
        self.kernel
            .dispatch_ranges(gpu, &bound, (n as u32).div_ceil(WORKGROUP).max(1));
    }

    /// Uploads the state's columns (its rates included, so that what the GPU leaves
    /// alone stays as the state has it), dispatches and downloads the rates: the GPU
    /// twin alone, for parity tests.
    pub fn rates(&self, gpu: &GpuContext, s: &SimState) -> BoundaryRates {
        let p = &s.particles;
        let n = p.len();
        let pos = storage(gpu, "pos", &p.pos);
        let vel = storage(gpu, "vel", &p.vel);
        let key = storage(gpu, "key", &p.key);
        let cell_begin = storage(gpu, "cell_begin", &s.cell_begin);
        let drho = storage(gpu, "drho", &p.drho);
        let visc = storage(gpu, "visc_max", &p.visc_max);
        let counters = storage(gpu, "counters", &[StepCounters::default()]);
        gpu.set_params(&s.params);
        gpu.set_grid(&s.grid.uniform(n as u32));
        self.dispatch(
            gpu,
            n,
            [&pos, &vel, &key, &cell_begin, &drho, &visc],
            &counters,
        );
        BoundaryRates {
            drho: download(gpu, &drho, n),
            visc_max: download(gpu, &visc, n),
            pairs: download::<StepCounters>(gpu, &counters, 1)[0].pairs as u64,
        }
    }
}
