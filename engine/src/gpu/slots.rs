//! Per-pass uniform values (a sort's digit, a reorder's column width) in one buffer, a
//! slot each, written only when a slot's value changes: a step records all its passes
//! before it is submitted, so each pass needs a slot of its own. A pass binds its slot
//! either as a range of its own (`binding`) or, for a `Kernel::with_dynamic`, as the
//! first slot (`dynamic`) moved to its own by a dynamic offset (`offset`).

use std::sync::Mutex;

use super::GpuContext;

pub struct Slots<T: bytemuck::Pod> {
    buffer: wgpu::Buffer,
    /// Bytes between slots: the adapter's uniform offset alignment.
    stride: u64,
    held: Mutex<Vec<Option<T>>>,
}

impl<T: bytemuck::Pod> Slots<T> {
    pub fn new(gpu: &GpuContext, label: &str, count: usize) -> Slots<T> {
        let align = gpu.device.limits().min_uniform_buffer_offset_alignment as u64;
        let stride = (std::mem::size_of::<T>() as u64).next_multiple_of(align);
        Slots {
            buffer: gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: stride * count.max(1) as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            stride,
            held: Mutex::new(vec![None; count]),
        }
    }

    /// A slot for each of `values`, written now: the variants of a kernel's settings
    /// (with or without XSPH, say), one bound per dispatch.
    pub fn of(gpu: &GpuContext, label: &str, values: &[T]) -> Slots<T> {
        let slots = Slots::new(gpu, label, values.len());
        for (i, value) in values.iter().enumerate() {
            slots.set(gpu, i, value);
        }
        slots
    }

    /// Makes slot `i` hold `value` (a write only if it held another).
    pub fn set(&self, gpu: &GpuContext, i: usize, value: &T) {
        let mut held = self.held.lock().expect("slots lock");
        let bytes = bytemuck::bytes_of(value);
        if held[i]
            .as_ref()
            .is_some_and(|h| bytemuck::bytes_of(h) == bytes)
        {
            return;
        }
        held[i] = Some(*value);
        gpu.write(&self.buffer, i as u64 * self.stride, bytes);
    }

    /// The first slot, to bind where the offset is dynamic: every pass shares the bind
    /// group.
    pub fn dynamic(&self) -> wgpu::BufferBinding<'_> {
        self.binding(0)
    }

    /// The dynamic offset of slot `i`.
    pub fn offset(&self, i: usize) -> u32 {
        (i as u64 * self.stride) as u32
    }

    /// Slot `i`, to bind.
    pub fn binding(&self, i: usize) -> wgpu::BufferBinding<'_> {
        wgpu::BufferBinding {
            buffer: &self.buffer,
            offset: i as u64 * self.stride,
            size: wgpu::BufferSize::new(std::mem::size_of::<T>() as u64),
        }
    }
}
