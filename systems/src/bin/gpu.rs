use glam::Vec3;
use sluice_engine::gpu::{Binding, GpuContext, Kernel, WORKGROUP, download, resolve, storage};
use sluice_engine::{Field, Grid, Kind};

/// What `shaders/bin.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Grid,
    Binding::Column(Field::Position),
    Binding::Column(Field::Kind),
    Binding::Column(Field::CellKey),
];

/// The GPU twin of `bin`: `shaders/bin.wgsl`, one thread per particle.
pub struct BinGpu {
    kernel: Kernel,
}

impl BinGpu {
    pub fn new(gpu: &GpuContext) -> BinGpu {
        BinGpu {
            kernel: Kernel::new(gpu, "bin.wgsl"),
        }
    }

    /// Dispatches over the `n` particles with the columns of `BINDINGS` (in its order)
    /// already on the GPU.
    pub fn dispatch(&self, gpu: &GpuContext, n: usize, columns: [&wgpu::Buffer; 3]) {
        let bound = resolve(gpu, BINDINGS, &columns, |b| {
            unreachable!("bin binds no {b:?}")
        });
        self.kernel
            .dispatch_ranges(gpu, &bound, (n as u32).div_ceil(WORKGROUP).max(1));
    }

    /// The sort keys of the particles, as `bin` computes them on the CPU.
    pub fn keys(&self, gpu: &GpuContext, grid: &Grid, pos: &[Vec3], kind: &[Kind]) -> Vec<u32> {
        let n = pos.len();
        let key = storage(gpu, "key", &vec![0u32; n]);
        gpu.set_grid(&grid.uniform(n as u32));
        let (pos, kind) = (storage(gpu, "pos", pos), storage(gpu, "kind", kind));
        self.dispatch(gpu, n, [&pos, &kind, &key]);
        download(gpu, &key, n)
    }
}
