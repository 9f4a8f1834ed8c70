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
/// copies them out and unmaps it for the next use. A device that is lost, or a map
/// that fails, is recorded as the context's fault and gives zeros: the step that asked
/// fails with the fault before anything reads them (`GpuContext::fault`).
pub fn read_mapped(gpu: &GpuContext, staging: &wgpu::Buffer, size: u64) -> Vec<u8> {
    gpu.count_download(size);
    let slice = staging.slice(..size);
    let mapped = std::sync::Arc::new(std::sync::Mutex::new(None));
    let answer = mapped.clone();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        if let Ok(mut a) = answer.lock() {
            *a = Some(result);
        }
    });
    if let Err(e) = gpu.device.poll(wgpu::PollType::wait_indefinitely()) {
        gpu.report_fault(format!("the GPU stopped while a download waited: {e}"));
    }
    let result = mapped.lock().ok().and_then(|mut a| a.take());
    match result {
        Some(Ok(())) => {}
        Some(Err(e)) => {
            gpu.report_fault(format!("a download from the GPU could not be mapped: {e}"));
            return vec![0; size as usize];
        }
        None => {
            gpu.report_fault("a download from the GPU never completed".to_owned());
            return vec![0; size as usize];
        }
    }
    let data = match slice.get_mapped_range() {
        Ok(view) => view.to_vec(),
        Err(e) => {
            gpu.report_fault(format!("a download from the GPU has no mapped range: {e}"));
            vec![0; size as usize]
        }
    };
    staging.unmap();
    data
}
