use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use sluice_engine::gpu::{GpuContext, Kernel, StepCounters, download, storage, uniform};
use sluice_engine::{SimState, View};

/// `Sweep` in `shaders/interact.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Sweep {
    xsph: u32,
    _pad: [u32; 3],
}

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
}

impl InteractGpu {
    pub fn new(gpu: &GpuContext) -> InteractGpu {
        InteractGpu {
            kernel: Kernel::new(gpu, "interact.wgsl"),
            unused: storage(gpu, "unused", &[0u32; 4]),
        }
    }

    /// Dispatches over the fluid particles of `s` with its columns in `columns`, in the
    /// shader's binding order, which is the system's declaration order (reads, then
    /// writes): pos, vel, rho, press, key, cell_begin, acc, drho, visc_max, vel_move
    /// (`None` without XSPH). The fluid's range comes from `cell_begin` on the GPU; the
    /// pairs are added to `counters`.
    pub fn dispatch(
        &self,
        gpu: &GpuContext,
        v: &View,
        columns: [Option<&wgpu::Buffer>; 10],
        counters: &wgpu::Buffer,
    ) {
        let xsph = columns[9].is_some();
        let sweep = Sweep {
            xsph: xsph as u32,
            _pad: [0; 3],
        };
        let params = uniform(gpu, "params", v.params);
        let grid = uniform(gpu, "grid", &v.grid.uniform(v.len as u32));
        let sweep = uniform(gpu, "sweep", &sweep);
        let mut buffers: Vec<&wgpu::Buffer> = vec![&params, &grid, &sweep];
        buffers.extend(columns.iter().map(|c| c.unwrap_or(&self.unused)));
        buffers.push(counters);
        // Every particle is an upper bound on the fluid ones.
        self.kernel.dispatch(gpu, &buffers, v.len as u32);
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
        self.dispatch(
            gpu,
            &View::of(s),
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
