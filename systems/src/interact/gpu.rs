use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use sluice_engine::gpu::{
    Binding, GpuContext, Kernel, Slots, StepCounters, WORKGROUP, download, resolve, storage,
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

/// What `shaders/interact.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Own("sweep"),
    Binding::Column(Field::Position),
    Binding::Column(Field::Velocity),
    Binding::Column(Field::Density),
    Binding::Column(Field::Pressure),
    Binding::Column(Field::CellKey),
    Binding::Column(Field::CellBegin),
    Binding::Column(Field::Acceleration),
    Binding::Column(Field::DensityRate),
    Binding::Column(Field::ViscMax),
    Binding::Column(Field::MoveVelocity),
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

/// The GPU twin of `interact`: `shaders/interact.wgsl`, one thread per fluid particle.
pub struct InteractGpu {
    kernel: Kernel,
    /// Bound in place of `vel_move` when XSPH is off.
    unused: wgpu::Buffer,
    /// `Sweep` without and with XSPH, written once.
    sweeps: Slots<Sweep>,
}

impl InteractGpu {
    pub fn new(gpu: &GpuContext) -> InteractGpu {
        InteractGpu::with_diffusion(gpu, None)
    }

    /// The kernel with density diffusion by `rule` (None: without).
    pub fn with_diffusion(gpu: &GpuContext, rule: Option<DiffusionRule>) -> InteractGpu {
        let sweeps = Slots::new(gpu, "sweep", 2);
        for xsph in 0..2 {
            let sweep = Sweep {
                xsph,
                diffusion: DiffusionRule::bits(rule),
                _pad: [0; 2],
            };
            sweeps.set(gpu, xsph as usize, &sweep);
        }
        InteractGpu {
            kernel: Kernel::new(gpu, "interact.wgsl"),
            unused: storage(gpu, "unused", &[0u32; 4]),
            sweeps,
        }
    }

    /// Dispatches over the fluid among `n` particles with its columns in `columns`, in the
    /// shader's binding order, which is the system's declaration order (reads, then
    /// writes): pos, vel, rho, press, key, cell_begin, acc, drho, visc_max, vel_move
    /// (`None` without XSPH). The fluid's range comes from `cell_begin` on the GPU; the
    /// pairs are added to `counters`.
    pub fn dispatch(
        &self,
        gpu: &GpuContext,
        n: usize,
        columns: [Option<&wgpu::Buffer>; 10],
        counters: &wgpu::Buffer,
    ) {
        let xsph = columns[9].is_some();
        let columns = columns.map(|c| c.unwrap_or(&self.unused));
        let bound = resolve(gpu, BINDINGS, &columns, |b| match b {
            Binding::Counters => counters.as_entire_buffer_binding(),
            _ => self.sweeps.binding(xsph as usize),
        });
        // Every particle is an upper bound on the fluid ones.
        self.kernel
            .dispatch_ranges(gpu, &bound, (n as u32).div_ceil(WORKGROUP).max(1));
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
        self.dispatch(
            gpu,
            n,
            [
                Some(&pos),
                Some(&vel),
                Some(&rho),
                Some(&press),
                Some(&key),
                Some(&cell_begin),
                Some(&acc),
                Some(&drho),
                Some(&visc),
                xsph.then_some(&vel_move),
            ],
            &counters,
        );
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
