use std::collections::HashMap;
use std::sync::Mutex;

use super::{GpuContext, source};

/// Threads per workgroup of every compute shader (`@workgroup_size(64)`).
pub const WORKGROUP: u32 = 64;

/// Bind groups a kernel keeps at most: more distinct sets of buffers than a step binds
/// means the buffers were replaced, and the old groups only hold them alive.
const CACHED: usize = 64;

/// What a bind group binds: (binding, buffer, offset, size).
type Key = Vec<(u32, wgpu::Buffer, u64, Option<wgpu::BufferSize>)>;

/// A compute shader of `shaders/`, ready to dispatch; its bindings are group 0. A
/// dispatch is recorded into the step's encoder (`GpuContext::encode`), not submitted,
/// and the bind group of a set of buffers is made once.
pub struct Kernel {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    binds: Mutex<HashMap<Key, wgpu::BindGroup>>,
}

impl Kernel {
    pub fn new(gpu: &GpuContext, shader: &str) -> Kernel {
        Kernel::entry(gpu, shader, "main")
    }

    /// A kernel of a shader with several entry points (the passes of one system).
    pub fn entry(gpu: &GpuContext, shader: &str, entry: &str) -> Kernel {
        Kernel::build(gpu, shader, entry, None)
    }

    /// As `entry`, with binding `dynamic` (a per-pass uniform) bound at an offset given
    /// at each dispatch (`dispatch_at`): the passes of a step share one bind group and
    /// one buffer of their values, whatever the pass.
    pub fn with_dynamic(gpu: &GpuContext, shader: &str, entry: &str, dynamic: u32) -> Kernel {
        Kernel::build(gpu, shader, entry, Some(dynamic))
    }

    fn build(gpu: &GpuContext, shader: &str, entry: &str, dynamic: Option<u32>) -> Kernel {
        let code = source(shader).expect("shaders are embedded at build time");
        // A layout with a dynamic offset must be stated: the one wgpu derives has none.
        let layout = dynamic.map(|d| {
            let entries = layout_entries(&code, entry, d);
            let layout = gpu
                .device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(shader),
                    entries: &entries,
                });
            let pipeline = gpu
                .device
                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(shader),
                    bind_group_layouts: &[Some(&layout)],
                    immediate_size: 0,
                });
            (layout, pipeline)
        });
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
                layout: layout.as_ref().map(|(_, p)| p),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            });
        Kernel {
            layout: match layout {
                Some((layout, _)) => layout,
                None => pipeline.get_bind_group_layout(0),
            },
            pipeline,
            binds: Mutex::new(HashMap::new()),
        }
    }

    /// Runs one thread per item over `threads` items, binding `buffers[i]` to binding i.
    pub fn dispatch(&self, gpu: &GpuContext, buffers: &[&wgpu::Buffer], threads: u32) {
        self.dispatch_groups(gpu, buffers, threads.div_ceil(WORKGROUP).max(1));
    }

    /// Runs `groups` workgroups, binding `buffers[i]` to binding i.
    pub fn dispatch_groups(&self, gpu: &GpuContext, buffers: &[&wgpu::Buffer], groups: u32) {
        let bound: Vec<(u32, wgpu::BufferBinding)> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| (i as u32, b.as_entire_buffer_binding()))
            .collect();
        self.dispatch_ranges(gpu, &bound, groups);
    }

    /// Runs `groups` workgroups with explicit (binding, buffer) pairs: an entry point
    /// of a shader with several binds only the bindings it uses.
    pub fn dispatch_bound(&self, gpu: &GpuContext, bound: &[(u32, &wgpu::Buffer)], groups: u32) {
        let bound: Vec<(u32, wgpu::BufferBinding)> = bound
            .iter()
            .map(|(i, b)| (*i, b.as_entire_buffer_binding()))
            .collect();
        self.dispatch_ranges(gpu, &bound, groups);
    }

    /// Runs `groups` workgroups with (binding, buffer range) pairs: a per-pass value is
    /// one slot of a buffer of them (`Slots`).
    pub fn dispatch_ranges(
        &self,
        gpu: &GpuContext,
        bound: &[(u32, wgpu::BufferBinding)],
        groups: u32,
    ) {
        self.dispatch_at(gpu, bound, &[], groups);
    }

    /// As `dispatch_ranges`, with the offset of a `with_dynamic` kernel's per-pass
    /// binding (`Slots::offset`), which `bound` binds at its first slot.
    pub fn dispatch_at(
        &self,
        gpu: &GpuContext,
        bound: &[(u32, wgpu::BufferBinding)],
        offsets: &[u32],
        groups: u32,
    ) {
        let key: Key = bound
            .iter()
            .map(|(i, b)| (*i, b.buffer.clone(), b.offset, b.size))
            .collect();
        let mut binds = self.binds.lock().expect("bind group cache lock");
        if !binds.contains_key(&key) {
            if binds.len() == CACHED {
                binds.clear();
            }
            let entries: Vec<wgpu::BindGroupEntry> = bound
                .iter()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: *i,
                    resource: wgpu::BindingResource::Buffer(b.clone()),
                })
                .collect();
            let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &self.layout,
                entries: &entries,
            });
            binds.insert(key.clone(), bind);
        }
        let bind = &binds[&key];
        gpu.encode(|encoder| {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: None,
                timestamp_writes: gpu.timer.as_ref().and_then(|t| t.next_pass()),
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, bind, offsets);
            pass.dispatch_workgroups(groups, 1, 1);
        });
    }
}

/// The group-0 layout of the buffers `entry` of `code` uses, as wgpu would derive it,
/// with binding `dynamic` taking a dynamic offset.
fn layout_entries(code: &str, entry: &str, dynamic: u32) -> Vec<wgpu::BindGroupLayoutEntry> {
    use naga::{AddressSpace, StorageAccess};
    let module = naga::front::wgsl::parse_str(code).expect("the embedded shaders parse");
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .expect("the embedded shaders validate");
    let index = module
        .entry_points
        .iter()
        .position(|e| e.name == entry)
        .unwrap_or_else(|| panic!("no entry point `{entry}`"));
    let used = info.get_entry_point(index);
    module
        .global_variables
        .iter()
        .filter(|(handle, _)| !used[*handle].is_empty())
        .filter_map(|(_, var)| {
            let binding = var.binding.as_ref().filter(|b| b.group == 0)?;
            let ty = match var.space {
                AddressSpace::Uniform => wgpu::BufferBindingType::Uniform,
                AddressSpace::Storage { access } => wgpu::BufferBindingType::Storage {
                    read_only: !access.contains(StorageAccess::STORE),
                },
                _ => return None,
            };
            Some(wgpu::BindGroupLayoutEntry {
                binding: binding.binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty,
                    has_dynamic_offset: binding.binding == dynamic,
                    min_binding_size: None,
                },
                count: None,
            })
        })
        .collect()
}
