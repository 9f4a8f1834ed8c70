use std::cell::Cell;

use bytemuck::{Pod, Zeroable};
use sluice_engine::gpu::{Binding, GpuContext, Kernel, Slots, WORKGROUP, download, resolve};
use sluice_engine::{Field, Params};

use super::{Maxima, Role};

/// `Reduction` in `shaders/reduce.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Reduction {
    groups: u32,
    role: u32,
    _pad: [u32; 2],
}

/// Workgroups of the first pass at most: enough to fill a large GPU, few enough for the
/// one-workgroup second pass.
const MAX_GROUPS: u32 = 1024;

/// The GPU twin of `reduce`: `shaders/reduce.wgsl`, a strided pass per workgroup and a
/// one-workgroup pass that writes dt on the GPU, where `integrate` reads it.
pub struct ReduceGpu {
    partial: Kernel,
    finish: Kernel,
    partials: wgpu::Buffer,
    /// Workgroups of the last `partial` pass: how many of `partials` are its own.
    groups: Cell<u32>,
    /// `Reduction` (rewritten only when the particle count changes the groups).
    reduction: Slots<Reduction>,
    role: Role,
    /// Bound as `dt_next` for Verlet, which has none.
    unused: wgpu::Buffer,
}

/// What `shaders/reduce.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Column(Field::CellBegin),
    Binding::Column(Field::Acceleration),
    Binding::Column(Field::Velocity),
    Binding::Column(Field::ViscMax),
    Binding::Own("partials"),
    Binding::Column(Field::TimeStep),
    Binding::Own("reduction"),
    // The `TimeStepNext` column where the system declares it (Symplectic), else a
    // placeholder the shader does not touch: an own buffer so that Verlet's reduction
    // binds no column it does not declare.
    Binding::Own("dt_next"),
];

/// The bindings each pass uses.
const PARTIAL: &[u32] = &[1, 2, 3, 4, 5, 6];
const FINISH: &[u32] = &[0, 6, 7, 8, 9];

impl ReduceGpu {
    pub fn new(gpu: &GpuContext, role: Role) -> ReduceGpu {
        ReduceGpu {
            partial: Kernel::entry(gpu, "reduce.wgsl", "partial"),
            finish: Kernel::entry(gpu, "reduce.wgsl", "finish"),
            partials: gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some("reduce partials"),
                // One more than the groups: the predictor's unclamped dt.
                size: (MAX_GROUPS as u64 + 1) * 16,
                // Copied out only to diagnose a step (`unclamped_dt`).
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            groups: Cell::new(0),
            reduction: Slots::new(gpu, "reduction", 1),
            role,
            unused: sluice_engine::gpu::storage(gpu, "unused", &[0u32; 4]),
        }
    }

    /// The dt the last dispatch found before its clamp to dt_min, from the maxima its
    /// first pass left: the shader writes only the clamped dt, and by the end of the
    /// step `integrate` has changed the velocities the maxima were taken over.
    pub fn unclamped_dt(&self, gpu: &GpuContext, params: &Params) -> f32 {
        if self.role == Role::Predictor {
            let all: Vec<[f32; 4]> = download(gpu, &self.partials, MAX_GROUPS as usize + 1);
            return all[MAX_GROUPS as usize][0];
        }
        let partials: Vec<[f32; 4]> = download(gpu, &self.partials, self.groups.get() as usize);
        let m = partials.iter().fold([0f32; 4], |m, p| {
            [m[0].max(p[0]), m[1].max(p[1]), m[2].max(p[2]), 0.0]
        });
        super::time_step(
            params,
            &Maxima {
                acc: m[0].sqrt(),
                vel: m[1].sqrt(),
                visc: m[2],
            },
        )
    }

    /// Writes dt (NaN if any maximum is not finite) to the first word of the `dt`
    /// column, with the columns of `BINDINGS` (cell_begin, acc, vel, visc_max, dt), and
    /// `dt_next` for Symplectic.
    pub fn dispatch(
        &self,
        gpu: &GpuContext,
        n: usize,
        columns: [&wgpu::Buffer; 5],
        dt_next: Option<&wgpu::Buffer>,
    ) {
        let groups = (n as u32).div_ceil(WORKGROUP).clamp(1, MAX_GROUPS);
        self.groups.set(groups);
        let reduction = Reduction {
            groups,
            role: self.role as u32,
            _pad: [0; 2],
        };
        let dt_next = dt_next.unwrap_or(&self.unused);
        self.reduction.set(gpu, 0, &reduction);
        let bound = resolve(gpu, BINDINGS, &columns, |b| match b {
            Binding::Own("partials") => self.partials.as_entire_buffer_binding(),
            Binding::Own("dt_next") => dt_next.as_entire_buffer_binding(),
            _ => self.reduction.binding(0),
        });
        let pass = |uses: &[u32]| -> Vec<(u32, wgpu::BufferBinding)> {
            bound
                .iter()
                .filter(|(i, _)| uses.contains(i))
                .cloned()
                .collect()
        };
        self.partial.dispatch_ranges(gpu, &pass(PARTIAL), groups);
        self.finish.dispatch_ranges(gpu, &pass(FINISH), 1);
    }
}
