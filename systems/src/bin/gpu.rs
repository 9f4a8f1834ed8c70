use glam::Vec3;
use sluice_engine::gpu::{GpuContext, Kernel, download, storage};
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
        n: usize,
        pos: &wgpu::Buffer,
        kind: &wgpu::Buffer,
        key: &wgpu::Buffer,
    ) {
        self.kernel
            .dispatch(gpu, &[gpu.uniforms.grid(), pos, kind, key], n as u32);
    }

    /// The sort keys of the particles, as `bin` computes them on the CPU.
    pub fn keys(&self, gpu: &GpuContext, grid: &Grid, pos: &[Vec3], kind: &[Kind]) -> Vec<u32> {
        let n = pos.len();
        let key = storage(gpu, "key", &vec![0u32; n]);
        gpu.set_grid(&grid.uniform(n as u32));
        let (pos, kind) = (storage(gpu, "pos", pos), storage(gpu, "kind", kind));
        self.dispatch(gpu, n, &pos, &kind, &key);
        download(gpu, &key, n)
    }
}
