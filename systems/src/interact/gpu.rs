use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use sluice_engine::SimState;
use sluice_engine::gpu::{GpuContext, Kernel, download, storage, uniform};
use sluice_engine::grid::REACH;

use crate::neighbours::Columns;

/// `Sweep` in `shaders/interact.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Sweep {
    first: u32,
    count: u32,
    xsph: u32,
    reach: u32,
}

/// What the GPU interaction computes for the fluid particles, as host columns.
pub struct GpuRates {
    pub acc: Vec<Vec3>,
    pub drho: Vec<f32>,
    pub visc_max: Vec<f32>,
    /// Empty when XSPH is off.
    pub vel_move: Vec<Vec3>,
    pub pairs: u64,
}

/// The GPU twin of `interact`: `shaders/interact.wgsl`, one thread per fluid particle.
///
/// So far it runs standalone (upload, dispatch, download) for the parity tests; the
/// executor does not yet keep columns resident on the GPU between systems.
pub struct InteractGpu {
    kernel: Kernel,
}

impl InteractGpu {
    pub fn new(gpu: &GpuContext) -> InteractGpu {
        InteractGpu {
            kernel: Kernel::new(gpu, "interact.wgsl"),
        }
    }

    /// The rates of the fluid particles of a state whose neighbour list is built.
    pub fn rates(&self, gpu: &GpuContext, s: &SimState, xsph: bool) -> GpuRates {
        let (p, grid, cell_begin) = (&s.params, &s.grid, &s.cell_begin);
        let fluid = s.fluid_range();
        let (first, count) = (fluid.start, fluid.len());
        let c = Columns {
            pos: &s.particles.pos,
            vel: &s.particles.vel,
            rho: &s.particles.rho,
            press: &s.particles.press,
            key: &s.particles.key,
        };
        let n = c.pos.len();
        let sweep = Sweep {
            first: first as u32,
            count: count as u32,
            xsph: xsph as u32,
            reach: REACH,
        };
        let acc = storage(gpu, "acc", &vec![Vec3::ZERO; count]);
        let drho = storage(gpu, "drho", &vec![0f32; count]);
        let visc = storage(gpu, "visc_max", &vec![0f32; count]);
        let vel_move = storage(
            gpu,
            "vel_move",
            &vec![Vec3::ZERO; if xsph { count } else { 1 }],
        );
        let pairs = storage(gpu, "pairs", &vec![0u32; count]);
        let buffers = [
            &uniform(gpu, "params", p),
            &uniform(gpu, "grid", &grid.uniform(n as u32)),
            &uniform(gpu, "sweep", &sweep),
            &storage(gpu, "pos", c.pos),
            &storage(gpu, "vel", c.vel),
            &storage(gpu, "rho", c.rho),
            &storage(gpu, "press", c.press),
            &storage(gpu, "key", c.key),
            &storage(gpu, "cell_begin", cell_begin),
            &acc,
            &drho,
            &visc,
            &vel_move,
            &pairs,
        ];
        self.kernel.dispatch(gpu, &buffers, count as u32);
        GpuRates {
            acc: download(gpu, &acc, count),
            drho: download(gpu, &drho, count),
            visc_max: download(gpu, &visc, count),
            vel_move: if xsph {
                download(gpu, &vel_move, count)
            } else {
                Vec::new()
            },
            pairs: download::<u32>(gpu, &pairs, count)
                .iter()
                .map(|&x| x as u64)
                .sum(),
        }
    }
}
