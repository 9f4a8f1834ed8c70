//! Where the current copy of each particle column lives, and the transfers between
//! the host's columns and their GPU buffers.

use std::collections::HashMap;

use super::GpuContext;
use super::transfer::download_bytes;
use crate::field::Field;
use crate::state::SimState;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Current {
    /// The host's copy is current; the GPU's, if any, is stale.
    Host,
    /// The GPU's copy is current; the host's is stale.
    Device,
    Both,
}

/// What GPU stages count during a step (`Counters` in `shaders/common/params.wgsl`),
/// read back once, at the end of the step, with dt: the only per-step readback of an
/// all-GPU step.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct StepCounters {
    /// Interacting pairs (`interact`, `confine`).
    pub pairs: u32,
    /// Fluid particles `exclude` marked this step.
    pub excluded: u32,
    /// Boundary particles `exclude` found with a density that is not finite.
    pub bad_boundary: u32,
    pub _pad: u32,
}

/// The GPU's copies of the columns and which side is current.
pub struct GpuColumns {
    pub ctx: GpuContext,
    buffers: HashMap<Field, wgpu::Buffer>,
    current: HashMap<Field, Current>,
    counters: wgpu::Buffer,
    /// The counters of the last finished step.
    pub last: StepCounters,
}

/// The bytes of a field's host column.
fn host_bytes(s: &SimState, f: Field) -> &[u8] {
    let p = &s.particles;
    match f {
        Field::Position => bytemuck::cast_slice(&p.pos),
        Field::Velocity => bytemuck::cast_slice(&p.vel),
        Field::VelocityPrev => bytemuck::cast_slice(&p.vel_prev),
        Field::Density => bytemuck::cast_slice(&p.rho),
        Field::DensityPrev => bytemuck::cast_slice(&p.rho_prev),
        Field::Pressure => bytemuck::cast_slice(&p.press),
        Field::Kind => bytemuck::cast_slice(&p.kind),
        Field::Id => bytemuck::cast_slice(&p.id),
        Field::CellKey => bytemuck::cast_slice(&p.key),
        Field::Acceleration => bytemuck::cast_slice(&p.acc),
        Field::DensityRate => bytemuck::cast_slice(&p.drho),
        Field::ViscMax => bytemuck::cast_slice(&p.visc_max),
        Field::MoveVelocity => bytemuck::cast_slice(&p.vel_move),
        Field::Order => bytemuck::cast_slice(&s.order),
        Field::CellBegin => bytemuck::cast_slice(&s.cell_begin),
        Field::TimeStep => bytemuck::bytes_of(&s.dt),
        Field::Pairs | Field::Stats | Field::Exclusions | Field::Gauges => {
            unreachable!("`{f}` has no GPU copy")
        }
    }
}

fn host_bytes_mut(s: &mut SimState, f: Field) -> &mut [u8] {
    let p = &mut s.particles;
    match f {
        Field::Position => bytemuck::cast_slice_mut(&mut p.pos),
        Field::Velocity => bytemuck::cast_slice_mut(&mut p.vel),
        Field::VelocityPrev => bytemuck::cast_slice_mut(&mut p.vel_prev),
        Field::Density => bytemuck::cast_slice_mut(&mut p.rho),
        Field::DensityPrev => bytemuck::cast_slice_mut(&mut p.rho_prev),
        Field::Pressure => bytemuck::cast_slice_mut(&mut p.press),
        Field::Kind => bytemuck::cast_slice_mut(&mut p.kind),
        Field::Id => bytemuck::cast_slice_mut(&mut p.id),
        Field::CellKey => bytemuck::cast_slice_mut(&mut p.key),
        Field::Acceleration => bytemuck::cast_slice_mut(&mut p.acc),
        Field::DensityRate => bytemuck::cast_slice_mut(&mut p.drho),
        Field::ViscMax => bytemuck::cast_slice_mut(&mut p.visc_max),
        Field::MoveVelocity => bytemuck::cast_slice_mut(&mut p.vel_move),
        Field::Order => bytemuck::cast_slice_mut(&mut s.order),
        Field::CellBegin => bytemuck::cast_slice_mut(&mut s.cell_begin),
        Field::TimeStep => bytemuck::bytes_of_mut(&mut s.dt),
        Field::Pairs | Field::Stats | Field::Exclusions | Field::Gauges => {
            unreachable!("`{f}` has no GPU copy")
        }
    }
}

impl GpuColumns {
    pub fn new(ctx: GpuContext) -> GpuColumns {
        let counters = super::storage(&ctx, "counters", &[StepCounters::default()]);
        GpuColumns {
            ctx,
            buffers: HashMap::new(),
            current: HashMap::new(),
            counters,
            last: StepCounters::default(),
        }
    }

    /// The step's counters, which GPU stages add to.
    pub fn counters(&self) -> &wgpu::Buffer {
        &self.counters
    }

    /// Zeroes the counters before a step's first GPU stage (queued, no wait).
    pub fn begin_step(&mut self) {
        self.ctx.queue.write_buffer(
            &self.counters,
            0,
            bytemuck::bytes_of(&StepCounters::default()),
        );
    }

    /// Reads back, in one transfer, the counters, dt (if the GPU computed it) and the
    /// number of live particles (if the GPU tabulated the cells), and applies them to
    /// the host's state: dt for the clock, pairs for the run's statistics, and the live
    /// count to drop the particles a GPU reorder moved past the end.
    pub fn finish_step(&mut self, s: &mut SimState) {
        let _span =
            tracing::info_span!("download", category = "transfer", field = "counters").entered();
        let counters = std::mem::size_of::<StepCounters>() as u64;
        let timestamps = self.ctx.timer.as_ref().map_or(0, |t| t.bytes());
        let staging = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("step readback"),
            size: counters + 8 + timestamps,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(&self.counters, 0, &staging, 0, counters);
        let dt_on_device = self.where_(Field::TimeStep) == Current::Device;
        if dt_on_device {
            encoder.copy_buffer_to_buffer(self.buffer(Field::TimeStep), 0, &staging, counters, 4);
        }
        let live_on_device = self.where_(Field::CellBegin) == Current::Device;
        if live_on_device {
            let end = 8 * s.grid.ncells() as u64;
            encoder.copy_buffer_to_buffer(
                self.buffer(Field::CellBegin),
                end,
                &staging,
                counters + 4,
                4,
            );
        }
        let timed = match &self.ctx.timer {
            Some(t) => t.copy_out(&mut encoder, &staging, counters + 8),
            None => Vec::new(),
        };
        self.ctx.queue.submit([encoder.finish()]);
        let words: Vec<u32> = {
            let slice = staging.slice(..);
            slice.map_async(wgpu::MapMode::Read, |_| {});
            self.ctx
                .device
                .poll(wgpu::PollType::wait_indefinitely())
                .expect("the GPU device was lost while reading back a step");
            let view = slice
                .get_mapped_range()
                .expect("a mapped staging buffer has a mapped range");
            bytemuck::pod_collect_to_vec(&view)
        };
        self.last = *bytemuck::from_bytes(bytemuck::cast_slice(&words[..4]));
        if let Some(timer) = &self.ctx.timer
            && !timed.is_empty()
        {
            let ticks: Vec<u64> = words[6..]
                .chunks_exact(2)
                .map(|w| w[0] as u64 | (w[1] as u64) << 32)
                .collect();
            timer.report(&timed, &ticks);
        }
        s.pairs += self.last.pairs as u64;
        if dt_on_device {
            s.dt = f32::from_bits(words[4]);
            self.current.insert(Field::TimeStep, Current::Both);
        }
        // The particles a reorder (on either side) moved past the end are dropped on the
        // host too; a CPU reorder has already done it.
        let live = if live_on_device {
            words[5] as usize
        } else {
            s.cell_begin
                .get(2 * s.grid.ncells() as usize)
                .map_or(s.particles.len(), |&n| n as usize)
        };
        if live < s.particles.len() {
            s.particles.truncate(live);
        }
    }

    fn where_(&self, f: Field) -> Current {
        self.current.get(&f).copied().unwrap_or(Current::Host)
    }

    /// The GPU buffer of a field (made current by `to_device` first).
    pub fn buffer(&self, f: Field) -> &wgpu::Buffer {
        &self.buffers[&f]
    }

    /// Makes the GPU copy of `f` current; uploads (in a "transfer" span) if it was not.
    pub fn to_device(&mut self, s: &SimState, f: Field) {
        if self.where_(f) != Current::Host {
            return;
        }
        self.upload(f, host_bytes(s, f));
    }

    /// Uploads `bytes` as the GPU copy of `f` (in a "transfer" span), growing its buffer
    /// to fit: for a GPU twin that resized the host column it writes.
    pub fn upload(&mut self, f: Field, bytes: &[u8]) {
        let _span =
            tracing::info_span!("upload", category = "transfer", field = f.as_str()).entered();
        // Buffers are at least 16 bytes: wgpu refuses empty ones, and a column of no
        // particles still binds.
        let size = (bytes.len() as u64).max(16).next_multiple_of(4);
        let fits = self.buffers.get(&f).is_some_and(|b| b.size() == size);
        if !fits {
            let buffer = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(f.as_str()),
                size,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.buffers.insert(f, buffer);
        }
        if !bytes.is_empty() {
            self.ctx.queue.write_buffer(&self.buffers[&f], 0, bytes);
        }
        self.current.insert(f, Current::Both);
    }

    /// Makes the host copy of `f` current; downloads (in a "transfer" span) if it was not.
    pub fn to_host(&mut self, s: &mut SimState, f: Field) {
        if self.where_(f) != Current::Device {
            return;
        }
        let _span =
            tracing::info_span!("download", category = "transfer", field = f.as_str()).entered();
        let dst = host_bytes_mut(s, f);
        let data = download_bytes(&self.ctx, &self.buffers[&f], dst.len() as u64);
        dst.copy_from_slice(&data);
        self.current.insert(f, Current::Both);
    }

    /// Records that a stage on the host (`device` false) or the GPU wrote `f`.
    pub fn wrote(&mut self, f: Field, device: bool) {
        self.current.insert(
            f,
            if device {
                Current::Device
            } else {
                Current::Host
            },
        );
    }

    /// Brings every field the GPU holds the only current copy of back to the host.
    pub fn sync(&mut self, s: &mut SimState) {
        let device: Vec<Field> = self
            .current
            .iter()
            .filter(|(_, c)| **c == Current::Device)
            .map(|(f, _)| *f)
            .collect();
        for f in device {
            self.to_host(s, f);
        }
    }
}
