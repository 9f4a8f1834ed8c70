use super::{GpuContext, source};

/// Threads per workgroup of every compute shader (`@workgroup_size(64)`).
pub const WORKGROUP: u32 = 64;

/// A compute shader of `shaders/`, ready to dispatch; its bindings are group 0,
/// numbered in the order of the buffers given to `dispatch`.
pub struct Kernel {
    pipeline: wgpu::ComputePipeline,
}

impl Kernel {
    pub fn new(gpu: &GpuContext, shader: &str) -> Kernel {
        Kernel::entry(gpu, shader, "main")
    }

    /// A kernel of a shader with several entry points (the passes of one system).
    pub fn entry(gpu: &GpuContext, shader: &str, entry: &str) -> Kernel {
        let code = source(shader).expect("shaders are embedded at build time");
        let module = gpu
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(shader),
                source: wgpu::ShaderSource::Wgsl(code.into()),
            });
        let pipeline = gpu
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(shader),
                layout: None,
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            });
        Kernel { pipeline }
    }

    /// Runs one thread per item over `threads` items, binding `buffers[i]` to binding i.
    pub fn dispatch(&self, gpu: &GpuContext, buffers: &[&wgpu::Buffer], threads: u32) {
        self.dispatch_groups(gpu, buffers, threads.div_ceil(WORKGROUP).max(1));
    }

    /// Runs `groups` workgroups, binding `buffers[i]` to binding i.
    pub fn dispatch_groups(&self, gpu: &GpuContext, buffers: &[&wgpu::Buffer], groups: u32) {
        let bound: Vec<(u32, &wgpu::Buffer)> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| (i as u32, *b))
            .collect();
        self.dispatch_bound(gpu, &bound, groups);
    }

    /// Runs `groups` workgroups with explicit (binding, buffer) pairs: an entry point
    /// of a shader with several binds only the bindings it uses.
    pub fn dispatch_bound(&self, gpu: &GpuContext, bound: &[(u32, &wgpu::Buffer)], groups: u32) {
        let entries: Vec<wgpu::BindGroupEntry> = bound
            .iter()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: *i,
                resource: b.as_entire_binding(),
            })
            .collect();
        let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: None,
                timestamp_writes: gpu.timer.as_ref().and_then(|t| t.next_pass()),
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
        gpu.queue.submit([encoder.finish()]);
    }
}
