use glam::Vec3;
use sluice_engine::gpu::{GpuContext, download, source, storage, uniform};
use sluice_engine::{Grid, Kind};

/// The GPU twin of `bin`: `shaders/bin.wgsl`, one thread per particle.
///
/// So far it runs standalone (upload, dispatch, download) for the parity tests; the
/// executor does not yet keep columns resident on the GPU between systems.
pub struct BinGpu {
    pipeline: wgpu::ComputePipeline,
}

/// Threads per workgroup, as `@workgroup_size` in the shader.
const WORKGROUP: u32 = 64;

impl BinGpu {
    pub fn new(gpu: &GpuContext) -> BinGpu {
        let code = source("bin.wgsl").expect("bin.wgsl is embedded");
        let module = gpu
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("bin"),
                source: wgpu::ShaderSource::Wgsl(code.into()),
            });
        let pipeline = gpu
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("bin"),
                layout: None,
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
        BinGpu { pipeline }
    }

    /// The sort keys of the particles, as `bin` computes them on the CPU.
    pub fn keys(&self, gpu: &GpuContext, grid: &Grid, pos: &[Vec3], kind: &[Kind]) -> Vec<u32> {
        let n = pos.len();
        let params = uniform(gpu, "grid", &grid.uniform(n as u32));
        let pos = storage(gpu, "pos", pos);
        let kind = storage(gpu, "kind", kind);
        let key = storage(gpu, "key", &vec![0u32; n]);
        let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("bin"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: pos.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: kind.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: key.as_entire_binding(),
                },
            ],
        });
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups((n as u32).div_ceil(WORKGROUP), 1, 1);
        }
        gpu.queue.submit([encoder.finish()]);
        download(gpu, &key, n)
    }
}
