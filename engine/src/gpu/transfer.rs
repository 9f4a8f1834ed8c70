use super::GpuContext;

/// A storage buffer holding `data` (copyable both ways).
pub fn storage<T: bytemuck::Pod>(gpu: &GpuContext, label: &str, data: &[T]) -> wgpu::Buffer {
    // wgpu refuses empty buffers; a column of no particles still binds.
    let bytes: &[u8] = bytemuck::cast_slice(data);
    let zero = [0u8; 4];
    gpu.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: if bytes.is_empty() { &zero } else { bytes },
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
    })
}

/// A uniform buffer holding `value`.
pub fn uniform<T: bytemuck::Pod>(gpu: &GpuContext, label: &str, value: &T) -> wgpu::Buffer {
    gpu.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::bytes_of(value),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    })
}

/// Copies the first `len` elements of a buffer back to the host (waits for the GPU).
pub fn download<T: bytemuck::Pod>(gpu: &GpuContext, buffer: &wgpu::Buffer, len: usize) -> Vec<T> {
    let bytes = download_bytes(gpu, buffer, (len * std::mem::size_of::<T>()) as u64);
    bytemuck::pod_collect_to_vec(&bytes)
}

/// Copies the first `size` bytes of a buffer back to the host (waits for the GPU),
/// in the submit of what the step recorded before it.
pub fn download_bytes(gpu: &GpuContext, buffer: &wgpu::Buffer, size: u64) -> Vec<u8> {
    if size == 0 {
        return Vec::new();
    }
    let mut held = gpu.staging.lock().expect("staging lock");
    // Mapped ranges are whole multiples of 4 bytes.
    let mapped = size.next_multiple_of(4);
    if held.as_ref().is_none_or(|b| b.size() < mapped) {
        *held = Some(gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("download"),
            size: mapped,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }));
    }
    let staging = held.as_ref().expect("allocated above");
    gpu.encode(|e| e.copy_buffer_to_buffer(buffer, 0, staging, 0, mapped));
    gpu.submit("transfer");
    read_mapped(gpu, staging, mapped)[..size as usize].to_vec()
}

/// Maps the first `size` bytes of a staging buffer whose copies were submitted, waits,
/// copies them out and unmaps it for the next use.
pub fn read_mapped(gpu: &GpuContext, staging: &wgpu::Buffer, size: u64) -> Vec<u8> {
    let slice = staging.slice(..size);
    slice.map_async(wgpu::MapMode::Read, |_| {});
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the GPU device was lost while waiting for a download");
    let data = {
        let view = slice
            .get_mapped_range()
            .expect("a mapped staging buffer has a mapped range");
        view.to_vec()
    };
    staging.unmap();
    data
}
