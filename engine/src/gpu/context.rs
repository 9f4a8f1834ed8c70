use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use wgpu::util::DeviceExt;

use super::{Recording, Uniforms};
use crate::grid::GridUniform;
use crate::params::Params;

/// The device every GPU system runs on.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Timestamps around every pass, where the adapter has timestamp queries.
    pub timer: Option<super::Timer>,
    /// The dispatches and copies not yet submitted.
    pub recording: Recording,
    pub uniforms: Uniforms,
    /// Bound where a shader declares a column the run does not have (XSPH's velocity
    /// without XSPH, the next dt without Symplectic) and does not touch it.
    placeholder: wgpu::Buffer,
    /// The same for a column a shader declares written: a dispatch may not bind one
    /// buffer both read-only and writable (interact without XSPH, in one process, has
    /// both kinds of placeholder).
    write_placeholder: wgpu::Buffer,
    /// The mappable buffer downloads go through, grown to the largest one so far.
    pub(super) staging: Mutex<Option<wgpu::Buffer>>,
    /// Buffers made through `create_buffer` so far: a step that makes none is checked.
    created: AtomicU64,
    /// Bytes read back from the GPU and written to it, so far.
    moved: [AtomicU64; 2],
    /// The first fault the device reported: lost, out of memory, or an error wgpu's
    /// default handler would have panicked on. The step that sees it fails with it
    /// (`GpuContext::fault`) instead of the process aborting, so the run's last
    /// checkpoint stays whole and a user can go on from it on another backend.
    fault: Arc<Mutex<Option<String>>>,
}

/// Keeps the first fault; those that follow from it say nothing new.
fn record(fault: &Mutex<Option<String>>, what: String) {
    let mut held = fault
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    held.get_or_insert(what);
}

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter could be opened ({reason}); adapters found: {}; run with --backend cpu",
        if found.is_empty() { "none".to_owned() } else { found.join(", ") }
    )]
    NoAdapter { reason: String, found: Vec<String> },
    #[error(
        "the scene is too large for the GPU adapter {adapter}: {what} needs {needs}, over its \
         limit {limit_name} = {limit}; use a coarser dp, or --backend cpu"
    )]
    TooLarge {
        adapter: String,
        what: &'static str,
        needs: u64,
        limit_name: &'static str,
        limit: u64,
    },
}

impl GpuContext {
    /// Checks a scene's columns and dispatches against the adapter's limits before a run
    /// starts, so that a scene too large fails with the limit named rather than with a
    /// validation error mid-run.
    pub fn check_fits(&self, particles: usize, nkeys: usize) -> Result<(), GpuError> {
        let limits = self.device.limits();
        let binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let groups = limits.max_compute_workgroups_per_dimension as u64;
        let per_group = super::WORKGROUP as u64;
        let checks = [
            (
                "a vector column (bytes, 12 a particle)",
                12 * particles as u64,
                "max_storage_buffer_binding_size",
                binding,
            ),
            (
                "the cell table (bytes, 4 a cell key)",
                4 * (nkeys as u64 + 1),
                "max_storage_buffer_binding_size",
                binding,
            ),
            (
                "one thread per particle (workgroups)",
                (particles as u64).div_ceil(per_group),
                "max_compute_workgroups_per_dimension",
                groups,
            ),
            (
                "one thread per cell key (workgroups)",
                (nkeys as u64 + 1).div_ceil(per_group),
                "max_compute_workgroups_per_dimension",
                groups,
            ),
        ];
        for (what, needs, limit_name, limit) in checks {
            if needs > limit {
                return Err(GpuError::TooLarge {
                    adapter: self.info.name.clone(),
                    what,
                    needs,
                    limit_name,
                    limit,
                });
            }
        }
        Ok(())
    }

    /// Opens the first high-performance adapter (`WGPU_BACKEND` may narrow the search),
    /// asking for the adapter's own limits: wgpu's defaults allow only 8 storage buffers
    /// per stage.
    pub fn new() -> Result<GpuContext, GpuError> {
        GpuContext::open(None)
    }

    /// For the `local`th rank on its node: the adapter of that index among the node's
    /// GPUs (cycling where there are fewer), or any, where none is a GPU (a software
    /// adapter is then shared).
    pub fn for_rank(local: usize) -> Result<GpuContext, GpuError> {
        GpuContext::open(Some(local))
    }

    fn open(local: Option<usize>) -> Result<GpuContext, GpuError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        if let Some(local) = local {
            let gpus: Vec<wgpu::Adapter> =
                pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
                    .into_iter()
                    .filter(|a| {
                        use wgpu::DeviceType::{DiscreteGpu, IntegratedGpu};
                        matches!(a.get_info().device_type, DiscreteGpu | IntegratedGpu)
                    })
                    .collect();
            let count = gpus.len();
            if let Some(adapter) = gpus.into_iter().nth(local % count.max(1)) {
                return GpuContext::with_adapter(adapter);
            }
        }
        let found = || -> Vec<String> {
            pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
                .iter()
                .map(|a| {
                    let i = a.get_info();
                    format!("{} ({:?})", i.name, i.backend)
                })
                .collect()
        };
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter {
            reason: e.to_string(),
            found: found(),
        })?;
        GpuContext::with_adapter(adapter)
    }

    fn with_adapter(adapter: wgpu::Adapter) -> Result<GpuContext, GpuError> {
        let found = || {
            let i = adapter.get_info();
            vec![format!("{} ({:?})", i.name, i.backend)]
        };
        let timestamps = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("sluice"),
            required_features: timestamps,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter {
            reason: e.to_string(),
            found: found(),
        })?;
        let fault = Arc::new(Mutex::new(None));
        let held = fault.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let what = match &e {
                wgpu::Error::OutOfMemory { .. } => format!("the GPU is out of memory ({e})"),
                _ => format!("the GPU reported an error: {e}"),
            };
            record(&held, what);
        }));
        let held = fault.clone();
        device.set_device_lost_callback(move |reason, message| {
            let why = match message.is_empty() {
                true => String::new(),
                false => format!(": {message}"),
            };
            record(&held, format!("the GPU device was lost ({reason:?}){why}"));
        });
        let timer = (!timestamps.is_empty()).then(|| super::Timer::new(&device, &queue));
        let placeholder_named = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            })
        };
        let placeholder = placeholder_named("placeholder");
        let write_placeholder = placeholder_named("write placeholder");
        Ok(GpuContext {
            uniforms: Uniforms::new(&device),
            placeholder,
            write_placeholder,
            device,
            queue,
            info: adapter.get_info(),
            timer,
            recording: Recording::default(),
            staging: Mutex::new(None),
            created: AtomicU64::new(0),
            moved: [AtomicU64::new(0), AtomicU64::new(0)],
            fault,
        })
    }

    /// The first fault the device reported, if it has: what it computed since cannot
    /// be trusted.
    pub fn fault(&self) -> Option<String> {
        self.fault
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .clone()
    }

    /// Records a fault found by the caller (a download that could not be mapped).
    pub fn report_fault(&self, what: String) {
        record(&self.fault, what);
    }

    /// The buffer bound in place of a column a shader declares but the run lacks.
    pub fn placeholder(&self) -> wgpu::BufferBinding<'_> {
        self.placeholder.as_entire_buffer_binding()
    }

    /// `placeholder` for a column the shader declares written.
    pub fn write_placeholder(&self) -> wgpu::BufferBinding<'_> {
        self.write_placeholder.as_entire_buffer_binding()
    }

    /// Makes a buffer, counted: every buffer of the systems is made here.
    pub fn create_buffer(&self, desc: &wgpu::BufferDescriptor) -> wgpu::Buffer {
        self.created.fetch_add(1, Ordering::Relaxed);
        self.device.create_buffer(desc)
    }

    /// Makes a buffer holding `contents`, counted as `create_buffer` counts.
    pub fn create_buffer_init(&self, desc: &wgpu::util::BufferInitDescriptor) -> wgpu::Buffer {
        self.created.fetch_add(1, Ordering::Relaxed);
        self.device.create_buffer_init(desc)
    }

    /// Buffers made so far (`create_buffer`, `create_buffer_init`).
    pub fn buffers_created(&self) -> u64 {
        self.created.load(Ordering::Relaxed)
    }

    /// Bytes (downloaded, uploaded) so far: what crossed between host and GPU, the
    /// readbacks and queued writes both.
    pub fn bytes_moved(&self) -> (u64, u64) {
        let [down, up] = &self.moved;
        (down.load(Ordering::Relaxed), up.load(Ordering::Relaxed))
    }

    /// Counts `bytes` read back from the GPU.
    pub fn count_download(&self, bytes: u64) {
        self.moved[0].fetch_add(bytes, Ordering::Relaxed);
    }

    /// `queue.submit`s so far.
    pub fn submits(&self) -> u64 {
        self.recording.submits()
    }

    /// Records into the step's encoder.
    pub fn encode<R>(&self, record: impl FnOnce(&mut wgpu::CommandEncoder) -> R) -> R {
        self.recording.encode(&self.device, record)
    }

    /// Submits what was recorded (`why` names the submit in the profile).
    pub fn submit(&self, why: &'static str) {
        self.recording.submit(&self.queue, why);
    }

    /// Writes `bytes` into `buffer` at `offset`. A queued write lands before every
    /// command buffer submitted after it, so what was recorded before the write is
    /// submitted first, or it would see the new bytes.
    pub fn write(&self, buffer: &wgpu::Buffer, offset: u64, bytes: &[u8]) {
        self.submit("write");
        self.moved[1].fetch_add(bytes.len() as u64, Ordering::Relaxed);
        self.queue.write_buffer(buffer, offset, bytes);
    }

    /// Makes the shared uniform hold `params` (a write only if they changed).
    pub fn set_params(&self, params: &Params) {
        if !self.uniforms.hold_params(params) {
            self.write(self.uniforms.params(), 0, bytemuck::bytes_of(params));
        }
    }

    /// Makes the shared uniform hold `grid` (a write only if it changed).
    pub fn set_grid(&self, grid: &GridUniform) {
        if !self.uniforms.hold_grid(grid) {
            self.write(self.uniforms.grid(), 0, bytemuck::bytes_of(grid));
        }
    }
}
