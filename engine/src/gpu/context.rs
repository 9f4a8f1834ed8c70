/// The device every GPU system runs on.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
}

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter could be opened ({reason}); adapters found: {}; run with --backend cpu",
        if found.is_empty() { "none".to_owned() } else { found.join(", ") }
    )]
    NoAdapter { reason: String, found: Vec<String> },
}

impl GpuContext {
    /// Opens the first high-performance adapter (`WGPU_BACKEND` may narrow the search),
    /// asking for the adapter's own limits: wgpu's defaults allow only 8 storage buffers
    /// per stage.
    pub fn new() -> Result<GpuContext, GpuError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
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
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("sluice"),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter {
            reason: e.to_string(),
            found: found(),
        })?;
        Ok(GpuContext {
            device,
            queue,
            info: adapter.get_info(),
        })
    }
}
