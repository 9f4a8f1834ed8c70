//! Where the current copy of each particle column lives, and the transfers between
//! the host's columns and their GPU buffers.

use std::collections::HashMap;

use super::transfer::{download_bytes, read_mapped};
use super::{Binding, GpuContext};
use crate::SystemInfo;
use crate::field::Field;
use crate::grid::GridUniform;
use crate::params::Params;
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
/// read back once, at the end of the step, in a `StepReadback`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct StepCounters {
    /// Interacting pairs (`interact`, `confine`), the low and high words of a u64: a
    /// step of 35M particles has more than 2^32.
    pub pairs_lo: u32,
    pub pairs_hi: u32,
    /// Fluid particles `exclude` marked this step.
    pub excluded: u32,
    /// Boundary particles `exclude` found with a density that is not finite.
    pub bad_boundary: u32,
}

impl StepCounters {
    pub fn pairs(&self) -> u64 {
        (self.pairs_hi as u64) << 32 | self.pairs_lo as u64
    }
}

/// What the end of a GPU step copies back, in one transfer: the only per-step readback
/// of an all-GPU step (the pass timestamps follow it in the staging buffer).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct StepReadback {
    pub counters: StepCounters,
    /// The step's dt, where the GPU computed it.
    pub dt: f32,
    /// Particles left in the cells (the last entry of `cell_begin`), where the GPU
    /// tabulated them: a reorder moves excluded particles past it.
    pub live: u32,
}

const READBACK: u64 = std::mem::size_of::<StepReadback>() as u64;

/// The GPU's copies of the columns and which side is current.
pub struct GpuColumns {
    pub ctx: GpuContext,
    buffers: HashMap<Field, wgpu::Buffer>,
    current: HashMap<Field, Current>,
    counters: wgpu::Buffer,
    /// Where the step's readback (and its timestamps) lands, made once.
    staging: wgpu::Buffer,
    /// The counters of the last finished step.
    pub last: StepCounters,
    /// The system whose GPU twin the executor runs now: it is handed only the columns
    /// it declares, as its `View` is (`None` between stages, for the executor).
    running: Option<SystemInfo>,
}

/// The bytes of a field's host column.
fn host_bytes(s: &SimState, f: Field) -> &[u8] {
    match f {
        Field::Order => bytemuck::cast_slice(&s.order),
        Field::CellBegin => bytemuck::cast_slice(&s.cell_begin),
        Field::TimeStep => bytemuck::bytes_of(&s.dt),
        Field::TimeStepNext => bytemuck::bytes_of(&s.dt_next),
        Field::Pairs | Field::Stats | Field::Exclusions | Field::Gauges | Field::Live => {
            unreachable!("`{f}` has no GPU copy")
        }
        particle => s.particles.bytes(particle),
    }
}

fn host_bytes_mut(s: &mut SimState, f: Field) -> &mut [u8] {
    match f {
        Field::Order => bytemuck::cast_slice_mut(&mut s.order),
        Field::CellBegin => bytemuck::cast_slice_mut(&mut s.cell_begin),
        Field::TimeStep => bytemuck::bytes_of_mut(&mut s.dt),
        Field::TimeStepNext => bytemuck::bytes_of_mut(&mut s.dt_next),
        Field::Pairs | Field::Stats | Field::Exclusions | Field::Gauges | Field::Live => {
            unreachable!("`{f}` has no GPU copy")
        }
        particle => s.particles.bytes_mut(particle),
    }
}

impl GpuColumns {
    pub fn new(ctx: GpuContext) -> GpuColumns {
        let counters = super::storage(&ctx, "counters", &[StepCounters::default()]);
        let timestamps = ctx.timer.as_ref().map_or(0, |t| t.capacity());
        let staging = ctx.create_buffer(&wgpu::BufferDescriptor {
            label: Some("step readback"),
            size: READBACK + timestamps,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        GpuColumns {
            ctx,
            buffers: HashMap::new(),
            current: HashMap::new(),
            counters,
            staging,
            last: StepCounters::default(),
            running: None,
        }
    }

    /// The step's counters, which GPU stages add to.
    pub fn counters(&self) -> &wgpu::Buffer {
        &self.counters
    }

    /// Opens a step's recording before its first GPU stage: the shared uniforms take
    /// this step's values (written only if they changed) and the counters are zeroed in
    /// the recording.
    pub fn begin_step(&mut self, params: &Params, grid: &GridUniform) {
        self.ctx.set_params(params);
        self.ctx.set_grid(grid);
        let counters = &self.counters;
        self.ctx.encode(|e| e.clear_buffer(counters, 0, None));
    }

    /// Submits the step's recording with the copies of its readback, waits, and applies
    /// what came back to the host's state: dt for the clock, pairs for the run's
    /// statistics, and the live count to drop the particles a GPU reorder moved past
    /// the end.
    pub fn finish_step(&mut self, s: &mut SimState) {
        let _span =
            tracing::info_span!("download", category = "transfer", field = "counters").entered();
        let dt_on_device = self.where_(Field::TimeStep) == Current::Device;
        let live_on_device = self.where_(Field::CellBegin) == Current::Device;
        let dt_at = std::mem::offset_of!(StepReadback, dt) as u64;
        let live_at = std::mem::offset_of!(StepReadback, live) as u64;
        let end = 8 * s.grid.ncells() as u64;
        let timed = self.ctx.encode(|e| {
            e.copy_buffer_to_buffer(&self.counters, 0, &self.staging, 0, dt_at);
            if dt_on_device {
                e.copy_buffer_to_buffer(
                    &self.buffers[&Field::TimeStep],
                    0,
                    &self.staging,
                    dt_at,
                    4,
                );
            }
            if live_on_device {
                e.copy_buffer_to_buffer(
                    &self.buffers[&Field::CellBegin],
                    end,
                    &self.staging,
                    live_at,
                    4,
                );
            }
            match &self.ctx.timer {
                Some(t) => t.copy_out(e, &self.staging, READBACK),
                None => Vec::new(),
            }
        });
        self.ctx.submit("step");
        let size = READBACK + 16 * timed.len() as u64;
        let bytes = read_mapped(&self.ctx, &self.staging, size);
        let back: StepReadback = bytemuck::pod_read_unaligned(&bytes[..READBACK as usize]);
        self.last = back.counters;
        if let Some(timer) = &self.ctx.timer
            && !timed.is_empty()
        {
            let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&bytes[READBACK as usize..]);
            timer.report(&timed, &ticks);
        }
        s.pairs += self.last.pairs();
        if dt_on_device {
            s.dt = back.dt;
            self.current.insert(Field::TimeStep, Current::Both);
        }
        // The particles a reorder (on either side) moved past the end are dropped on the
        // host too; a CPU reorder has already done it.
        let live = if live_on_device {
            back.live as usize
        } else {
            s.cell_begin
                .get(2 * s.grid.ncells() as usize)
                .map_or(s.particles.len(), |&n| n as usize)
        };
        if live < s.particles.len() {
            s.particles.truncate(live);
        }
    }

    /// Submits what the step recorded so far and reads back its counters to `last`,
    /// without applying anything to the state: the step goes on, its counters go on
    /// counting, and `finish_step` applies them at its end.
    pub fn settle(&mut self) {
        let _span =
            tracing::info_span!("download", category = "transfer", field = "counters").entered();
        let size = std::mem::size_of::<StepCounters>() as u64;
        self.ctx
            .encode(|e| e.copy_buffer_to_buffer(&self.counters, 0, &self.staging, 0, size));
        self.ctx.submit("settle");
        let bytes = read_mapped(&self.ctx, &self.staging, size);
        self.last = bytemuck::pod_read_unaligned(&bytes);
    }

    fn where_(&self, f: Field) -> Current {
        self.current.get(&f).copied().unwrap_or(Current::Host)
    }

    /// The buffer of each binding of a dispatch that is not a shared uniform: what `own`
    /// gives (the twin's own buffers, a placeholder in place of a column), else the
    /// column (checked against the running system's declaration) or the counters.
    pub fn bind<'a>(
        &'a self,
        own: impl Fn(Binding) -> Option<wgpu::BufferBinding<'a>>,
    ) -> impl Fn(Binding) -> wgpu::BufferBinding<'a> {
        move |b| {
            own(b).unwrap_or_else(|| match b {
                Binding::Read(f) | Binding::Write(f) => self.buffer(f).as_entire_buffer_binding(),
                Binding::Counters => self.counters.as_entire_buffer_binding(),
                _ => panic!("the twin gives no buffer for `{}`", b.name()),
            })
        }
    }

    /// Hands the columns to `system`'s GPU twin (until `leave`): from now on only those
    /// it declares.
    pub fn enter(&mut self, system: &SystemInfo) {
        self.running = Some(system.clone());
    }

    /// The executor has the columns again.
    pub fn leave(&mut self) {
        self.running = None;
    }

    /// The GPU buffer of a field (made current by `to_device` first).
    ///
    /// # Panics
    /// If a system's twin runs and does not declare `f` read or written: its
    /// declaration and its code disagree, and the executor would not keep `f` current.
    #[track_caller]
    pub fn buffer(&self, f: Field) -> &wgpu::Buffer {
        if let Some(system) = &self.running {
            assert!(
                system.reads.contains(&f) || system.writes.contains(&f),
                "system `{}` binds `{f}` on the GPU, which it does not declare (add it to \
                 its reads or writes)",
                system.name
            );
        }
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
    ///
    /// # Panics
    /// If a system's twin runs and does not declare `f` written.
    #[track_caller]
    pub fn upload(&mut self, f: Field, bytes: &[u8]) {
        self.check_writes(f, "uploads");
        let _span =
            tracing::info_span!("upload", category = "transfer", field = f.as_str()).entered();
        // Buffers are at least 16 bytes: wgpu refuses empty ones, and a column of no
        // particles still binds.
        let size = (bytes.len() as u64).max(16).next_multiple_of(4);
        let fits = self.buffers.get(&f).is_some_and(|b| b.size() == size);
        if !fits {
            let buffer = self.column_buffer(f, size);
            self.buffers.insert(f, buffer);
        }
        if !bytes.is_empty() {
            self.ctx.write(&self.buffers[&f], 0, bytes);
        }
        self.current.insert(f, Current::Both);
    }

    /// Makes the GPU column of `f` hold `to` particles, of which the first `kept` (of
    /// what it held) stay: a twin that adds particles on the GPU (`exchange`,
    /// `migrate`) grows the buffer here, by a quarter more than asked, so that a halo
    /// that grows by a few particles a step does not reallocate every step.
    ///
    /// # Panics
    /// If a system's twin runs and does not declare `f` written.
    #[track_caller]
    pub fn resize(&mut self, f: Field, kept: usize, to: usize) {
        self.check_writes(f, "resizes");
        let words = f.words() as u64 * 4;
        let needed = (to as u64 * words).max(16);
        if self.buffers.get(&f).is_some_and(|b| b.size() >= needed) {
            return;
        }
        let grown = self.column_buffer(f, (needed + needed / 4).next_multiple_of(4));
        if let Some(old) = self.buffers.get(&f) {
            let bytes = (kept.min(to) as u64 * words).min(old.size());
            if bytes > 0 {
                self.ctx
                    .encode(|e| e.copy_buffer_to_buffer(old, 0, &grown, 0, bytes));
            }
        }
        self.buffers.insert(f, grown);
    }

    /// Writes `bytes` into the GPU column of `f` from particle `first` on (the column
    /// must hold them: `resize`).
    ///
    /// # Panics
    /// If a system's twin runs and does not declare `f` written.
    #[track_caller]
    pub fn write_from(&self, f: Field, first: usize, bytes: &[u8]) {
        self.check_writes(f, "writes");
        if !bytes.is_empty() {
            let at = first as u64 * f.words() as u64 * 4;
            self.ctx.write(&self.buffers[&f], at, bytes);
        }
    }

    /// Zeroes particles `first..first + count` of the GPU column of `f`, as
    /// `Particles::append` zeroes the per-step columns of the particles it adds.
    ///
    /// # Panics
    /// If a system's twin runs and does not declare `f` written.
    #[track_caller]
    pub fn zero(&self, f: Field, first: usize, count: usize) {
        self.check_writes(f, "zeroes");
        let words = f.words() as u64 * 4;
        if count > 0 {
            let buffer = &self.buffers[&f];
            let at = first as u64 * words;
            self.ctx
                .encode(|e| e.clear_buffer(buffer, at, Some(count as u64 * words)));
        }
    }

    /// A buffer for the column of `f`, of `size` bytes.
    fn column_buffer(&self, f: Field, size: u64) -> wgpu::Buffer {
        self.ctx.create_buffer(&wgpu::BufferDescriptor {
            label: Some(f.as_str()),
            size,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    #[track_caller]
    fn check_writes(&self, f: Field, what: &str) {
        if let Some(system) = &self.running {
            assert!(
                system.writes.contains(&f),
                "system `{}` {what} `{f}`, which it does not declare (add it to its writes)",
                system.name
            );
        }
    }

    /// The first `count` particles of the GPU column of `f` (in a "transfer" span), for
    /// a twin that takes a column through the host itself: `rebalance` on a new cut.
    ///
    /// # Panics
    /// If a system's twin runs and does not declare `f` read or written.
    #[track_caller]
    pub fn download(&self, f: Field, count: usize) -> Vec<u8> {
        let buffer = self.buffer(f);
        let _span =
            tracing::info_span!("download", category = "transfer", field = f.as_str()).entered();
        download_bytes(&self.ctx, buffer, (count * f.words() as usize * 4) as u64)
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
