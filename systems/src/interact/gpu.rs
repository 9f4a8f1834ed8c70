use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use sluice_engine::gpu::{
    Binding, GpuColumns, GpuContext, Kernel, Slots, StepCounters, download, storage,
};
use sluice_engine::{Field, SimState};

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
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Uniform("sweep", "Sweep"),
    Binding::Read(Field::Position),
    Binding::Read(Field::Velocity),
    Binding::Read(Field::Density),
    Binding::Read(Field::Pressure),
    Binding::Read(Field::CellKey),
    Binding::Read(Field::CellBegin),
    Binding::Write(Field::Acceleration),
    Binding::Write(Field::DensityRate),
    Binding::Write(Field::ViscMax),
    Binding::Write(Field::MoveVelocity),
    Binding::Counters,
];

/// What the GPU interaction computed, as host columns (full length).
pub struct GpuRates {
    pub acc: Vec<Vec3>,
    pub drho: Vec<f32>,
    pub visc_max: Vec<f32>,
    /// Empty when XSPH is off.
    pub vel_move: Vec<Vec3>,
    pub pairs: u64,
}

/// The GPU twin of `interact`: `shaders/interact.wgsl`, one thread per particle (every
/// particle is an upper bound on the fluid ones).
pub struct InteractGpu {
    kernel: Kernel,
    /// `Sweep` without and with XSPH, written once.
    sweeps: Slots<Sweep>,
}

impl InteractGpu {
    pub fn new(gpu: &GpuContext) -> InteractGpu {
        InteractGpu::with_diffusion(gpu, None)
    }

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

    /// Uploads the state's columns, dispatches and downloads the rates: the GPU twin
    /// alone, for parity tests.
    pub fn rates(&self, gpu: &GpuContext, s: &SimState, xsph: bool) -> GpuRates {
        let p = &s.particles;
        let n = p.len();
        let pos = storage(gpu, "pos", &p.pos);
        let vel = storage(gpu, "vel", &p.vel);
        let rho = storage(gpu, "rho", &p.rho);
        let press = storage(gpu, "press", &p.press);
        let key = storage(gpu, "key", &p.key);
        let cell_begin = storage(gpu, "cell_begin", &s.cell_begin);
        let acc = storage(gpu, "acc", &vec![Vec3::ZERO; n]);
        let drho = storage(gpu, "drho", &vec![0f32; n]);
        let visc = storage(gpu, "visc_max", &vec![0f32; n]);
        let vel_move = storage(gpu, "vel_move", &vec![Vec3::ZERO; n]);
        let counters = storage(gpu, "counters", &[StepCounters::default()]);
        gpu.set_params(&s.params);
        gpu.set_grid(&s.grid.uniform(n as u32));
        let sweep = self.sweeps.binding(xsph as usize);
        self.kernel.dispatch(gpu, n as u32, |b| match b.field() {
            Some(f) => match f {
                Field::Position => &pos,
                Field::Velocity => &vel,
                Field::Density => &rho,
                Field::Pressure => &press,
                Field::CellKey => &key,
                Field::CellBegin => &cell_begin,
                Field::Acceleration => &acc,
                Field::DensityRate => &drho,
                Field::ViscMax => &visc,
                _ => &vel_move,
            }
            .as_entire_buffer_binding(),
            None if b == Binding::Counters => counters.as_entire_buffer_binding(),
            None => sweep.clone(),
        });
        let pairs = download::<StepCounters>(gpu, &counters, 1)[0].pairs as u64;
        GpuRates {
            acc: download(gpu, &acc, n),
            drho: download(gpu, &drho, n),
            visc_max: download(gpu, &visc, n),
            vel_move: if xsph {
                download(gpu, &vel_move, n)
            } else {
                Vec::new()
            },
            pairs,
        }
    }
}
