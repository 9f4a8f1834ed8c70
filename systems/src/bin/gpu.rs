use glam::Vec3;
use sluice_engine::gpu::{GpuContext, Kernel, download, storage, uniform};
use sluice_engine::{Grid, Kind};

/// The GPU twin of `bin`: `shaders/bin.wgsl`, one thread per particle.
///
pub struct BinGpu {
    kernel: Kernel,
}

impl BinGpu {
    pub fn new(gpu: &GpuContext) -> BinGpu {
        BinGpu {
            kernel: Kernel::new(gpu, "bin.wgsl"),
        }
    }

    /// Dispatches over all particles with the columns already on the GPU.
    pub fn dispatch(
        &self,
        gpu: &GpuContext,
        grid: &Grid,
        n: usize,
        pos: &wgpu::Buffer,
        kind: &wgpu::Buffer,
        key: &wgpu::Buffer,
    ) {
        let uniform = uniform(gpu, "grid", &grid.uniform(n as u32));
        self.kernel
            .dispatch(gpu, &[&uniform, pos, kind, key], n as u32);
    }

    /// The sort keys of the particles, as `bin` computes them on the CPU.
    pub fn keys(&self, gpu: &GpuContext, grid: &Grid, pos: &[Vec3], kind: &[Kind]) -> Vec<u32> {
        let n = pos.len();
        let key = storage(gpu, "key", &vec![0u32; n]);
        let buffers = [
            &uniform(gpu, "grid", &grid.uniform(n as u32)),
            &storage(gpu, "pos", pos),
            &storage(gpu, "kind", kind),
            &key,
        ];
        self.kernel.dispatch(gpu, &buffers, n as u32);
        download(gpu, &key, n)
    }
}
