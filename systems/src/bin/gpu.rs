use glam::Vec3;
use sluice_engine::gpu::{GpuContext, Kernel, download, storage, uniform};
use sluice_engine::{Grid, Kind};

/// The GPU twin of `bin`: `shaders/bin.wgsl`, one thread per particle.
///
/// So far it runs standalone (upload, dispatch, download) for the parity tests; the
/// executor does not yet keep columns resident on the GPU between systems.
pub struct BinGpu {
    kernel: Kernel,
}

impl BinGpu {
    pub fn new(gpu: &GpuContext) -> BinGpu {
        BinGpu {
            kernel: Kernel::new(gpu, "bin.wgsl"),
        }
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
