use sluice_engine::gpu::{Binding, GpuContext, Kernel, StepCounters, download, storage};
use sluice_engine::{Field, SimState};

/// What the GPU's boundary continuity computed, as host columns (full length).
pub struct BoundaryRates {
    pub drho: Vec<f32>,
    pub visc_max: Vec<f32>,
    pub pairs: u64,
}

/// What `shaders/confine.wgsl` binds, binding i at index i: the system's columns less
/// the density, which the continuity of a boundary particle does not use. The
/// boundary's range comes from `cell_begin` on the GPU; the pairs are added to the
/// counters. Outputs are full columns, of which only the boundary's entries are written.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Read(Field::Position),
    Binding::Read(Field::Velocity),
    Binding::Read(Field::CellKey),
    Binding::Read(Field::CellBegin),
    Binding::Write(Field::DensityRate),
    Binding::Write(Field::ViscMax),
    Binding::Counters,
];

/// The GPU twin of `confine`, one thread per particle (every particle is an upper bound
/// on the boundary ones).
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "confine.wgsl", BINDINGS)
}

/// Uploads the state's columns (its rates included, so that what the GPU leaves alone
/// stays as the state has it), dispatches and downloads the rates: the GPU twin alone,
/// for parity tests.
pub fn gpu_rates(gpu: &GpuContext, s: &SimState) -> BoundaryRates {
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
    kernel(gpu).dispatch(gpu, n as u32, |b| {
        match b.field() {
            Some(Field::Position) => &pos,
            Some(Field::Velocity) => &vel,
            Some(Field::CellKey) => &key,
            Some(Field::CellBegin) => &cell_begin,
            Some(Field::DensityRate) => &drho,
            Some(Field::ViscMax) => &visc,
            _ => &counters,
        }
        .as_entire_buffer_binding()
    });
    BoundaryRates {
        drho: download(gpu, &drho, n),
        visc_max: download(gpu, &visc, n),
        pairs: download::<StepCounters>(gpu, &counters, 1)[0].pairs as u64,
    }
}
