//! The uniforms every system binds (the run's parameters and the grid), one buffer each
//! for the whole run, rewritten only when their value changes: the grid's particle count
//! changes only after an exclusion, the parameters never.

use std::sync::Mutex;

use crate::grid::GridUniform;
use crate::params::Params;

pub struct Uniforms {
    params: wgpu::Buffer,
    grid: wgpu::Buffer,
    /// The values the buffers hold (`None` before the first write).
    held_params: Mutex<Option<Params>>,
    held_grid: Mutex<Option<GridUniform>>,
}

fn buffer<T>(device: &wgpu::Device, label: &str) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: std::mem::size_of::<T>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Whether `held` already is `value`; if not, it becomes it and the caller writes it.
/// Bytes, not floats, are compared: a NaN parameter is still the value held.
fn hold<T: bytemuck::Pod>(held: &Mutex<Option<T>>, value: &T) -> bool {
    let mut held = held.lock().expect("uniforms lock");
    if held
        .as_ref()
        .is_some_and(|h| bytemuck::bytes_of(h) == bytemuck::bytes_of(value))
    {
        return true;
    }
    *held = Some(*value);
    false
}

impl Uniforms {
    pub fn new(device: &wgpu::Device) -> Uniforms {
        Uniforms {
            params: buffer::<Params>(device, "params"),
            grid: buffer::<GridUniform>(device, "grid"),
            held_params: Mutex::new(None),
            held_grid: Mutex::new(None),
        }
    }

    pub fn params(&self) -> &wgpu::Buffer {
        &self.params
    }

    pub fn grid(&self) -> &wgpu::Buffer {
        &self.grid
    }

    pub(super) fn hold_params(&self, params: &Params) -> bool {
        hold(&self.held_params, params)
    }

    pub(super) fn hold_grid(&self, grid: &GridUniform) -> bool {
        hold(&self.held_grid, grid)
    }
}
