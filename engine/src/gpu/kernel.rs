use std::collections::HashMap;
use std::sync::Mutex;

use super::{Binding, GpuColumns, GpuContext, source};

/// Threads per workgroup of every compute shader (`@workgroup_size(64)`).
pub const WORKGROUP: u32 = 64;

/// Bind groups a kernel keeps at most: more distinct sets of buffers than a step binds
/// means the buffers were replaced, and the old groups only hold them alive.
const CACHED: usize = 64;

/// What a bind group binds: (binding, buffer, offset, size).
type Key = Vec<(u32, wgpu::Buffer, u64, Option<wgpu::BufferSize>)>;

/// A compute shader of `shaders/`, ready to dispatch, with the bindings its twin
/// declares (group 0). A dispatch is recorded into the step's encoder
/// (`GpuContext::encode`), not submitted, binds the buffers of the bindings its entry
/// point uses, found by binding (never by position), and makes the bind group of a set
/// of buffers once.
pub struct Kernel {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    bindings: &'static [Binding],
    /// The bindings the entry point uses: an entry point of a shader with several
    /// binds only those (its layout has no others).
    used: Vec<u32>,
    binds: Mutex<HashMap<Key, wgpu::BindGroup>>,
}

impl Kernel {
    /// The `main` entry point of `shader`, whose `#bindings` are `bindings`.
    pub fn new(gpu: &GpuContext, shader: &str, bindings: &'static [Binding]) -> Kernel {
        Kernel::entry(gpu, shader, "main", bindings)
    }

    /// A kernel of a shader with several entry points (the passes of one system).
    pub fn entry(
        gpu: &GpuContext,
        shader: &str,
        entry: &str,
        bindings: &'static [Binding],
    ) -> Kernel {
        Kernel::build(gpu, shader, entry, bindings, None)
    }

    /// As `entry`, with binding `dynamic` (a per-pass uniform) bound at an offset given
    /// at each dispatch (`dispatch_at`): the passes of a step share one bind group and
    /// one buffer of their values, whatever the pass.
    pub fn with_dynamic(
        gpu: &GpuContext,
        shader: &str,
        entry: &str,
        bindings: &'static [Binding],
        dynamic: Binding,
    ) -> Kernel {
        let at = Binding::at(bindings, dynamic);
        Kernel::build(gpu, shader, entry, bindings, Some(at))
    }

    fn build(
        gpu: &GpuContext,
        shader: &str,
        entry: &str,
        bindings: &'static [Binding],
        dynamic: Option<u32>,
    ) -> Kernel {
        let code = source(shader, bindings).expect("shaders are embedded at build time");
        // The layout is stated rather than derived by wgpu: a dynamic offset must be,
        // and the bindings the entry point uses come with it.
        let entries = layout_entries(&code, entry, dynamic);
        let layout = gpu
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(shader),
                entries: &entries,
            });
        let pipeline_layout = gpu
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(shader),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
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
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            });
        Kernel {
            layout,
            pipeline,
            bindings,
            used: entries.iter().map(|e| e.binding).collect(),
            binds: Mutex::new(HashMap::new()),
        }
    }

    /// Runs one thread per item over `threads` items, with the columns and counters of
    /// `g` (checked against the running system's declaration) and the buffers `own`
    /// gives: the twin's own, and any it binds in place of a column (a placeholder).
    pub fn dispatch_over<'a>(
        &self,
        g: &'a GpuColumns,
        threads: u32,
        own: impl Fn(Binding) -> Option<wgpu::BufferBinding<'a>>,
    ) {
        self.dispatch(&g.ctx, threads, g.bind(own));
    }

    /// Runs one thread per item over `threads` items; `bind` gives the buffer of every
    /// binding but the shared uniforms.
    pub fn dispatch<'a>(
        &self,
        gpu: &'a GpuContext,
        threads: u32,
        bind: impl Fn(Binding) -> wgpu::BufferBinding<'a>,
    ) {
        self.dispatch_groups(gpu, threads.div_ceil(WORKGROUP).max(1), bind);
    }

    /// Runs `groups` workgroups; `bind` as for `dispatch`.
    pub fn dispatch_groups<'a>(
        &self,
        gpu: &'a GpuContext,
        groups: u32,
        bind: impl Fn(Binding) -> wgpu::BufferBinding<'a>,
    ) {
        self.record(gpu, groups, &[], bind);
    }

    /// As `dispatch_groups`, with the offset of a `with_dynamic` kernel's per-pass
    /// binding (`Slots::offset`), which `bind` binds at its first slot.
    pub fn dispatch_at<'a>(
        &self,
        gpu: &'a GpuContext,
        groups: u32,
        offset: u32,
        bind: impl Fn(Binding) -> wgpu::BufferBinding<'a>,
    ) {
        self.record(gpu, groups, &[offset], bind);
    }

    fn record<'a>(
        &self,
        gpu: &'a GpuContext,
        groups: u32,
        offsets: &[u32],
        bind: impl Fn(Binding) -> wgpu::BufferBinding<'a>,
    ) {
        let bound: Vec<(u32, wgpu::BufferBinding<'a>)> = self
            .used
            .iter()
            .map(|&i| {
                let buffer = match self.bindings[i as usize] {
                    Binding::Params => gpu.uniforms.params().as_entire_buffer_binding(),
                    Binding::Grid => gpu.uniforms.grid().as_entire_buffer_binding(),
                    b => bind(b),
                };
                (i, buffer)
            })
            .collect();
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
/// with binding `dynamic` (if any) taking a dynamic offset.
fn layout_entries(
    code: &str,
    entry: &str,
    dynamic: Option<u32>,
) -> Vec<wgpu::BindGroupLayoutEntry> {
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
                    has_dynamic_offset: Some(binding.binding) == dynamic,
                    min_binding_size: None,
                },
                count: None,
            })
        })
        .collect()
}
