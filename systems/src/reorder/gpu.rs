use bytemuck::{Pod, Zeroable};
use sluice_engine::gpu::{GpuContext, Kernel, uniform};

/// `Gather` in `shaders/reorder.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Gather {
    count: u32,
    width: u32,
    _pad: [u32; 2],
}

/// The GPU twin of `reorder`: `shaders/reorder.wgsl`, one thread per particle and a
/// dispatch per column, through a scratch buffer copied back (the columns keep their
/// buffers, so nothing else has to rebind).
pub struct ReorderGpu {
    kernel: Kernel,
    scratch: Option<wgpu::Buffer>,
}

impl ReorderGpu {
    pub fn new(gpu: &GpuContext) -> ReorderGpu {
        ReorderGpu {
            kernel: Kernel::new(gpu, "reorder.wgsl"),
            scratch: None,
        }
    }

    /// `column[i] = column[order[i]]` for the first `n` elements of `width` words.
    pub fn permute(
        &mut self,
        gpu: &GpuContext,
        order: &wgpu::Buffer,
        column: &wgpu::Buffer,
        n: usize,
        width: u32,
    ) {
        let bytes = (n as u64 * width as u64 * 4).max(4);
        if self.scratch.as_ref().is_none_or(|b| b.size() < bytes) {
            self.scratch = Some(gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("reorder scratch"),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }));
        }
        let scratch = self.scratch.as_ref().expect("allocated above");
        let params = uniform(
            gpu,
            "gather",
            &Gather {
                count: n as u32,
                width,
                _pad: [0; 2],
            },
        );
        self.kernel
            .dispatch(gpu, &[&params, order, column, scratch], n as u32);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(scratch, 0, column, 0, bytes);
        gpu.queue.submit([encoder.finish()]);
    }
}
