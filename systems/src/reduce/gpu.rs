use std::cell::Cell;

use bytemuck::{Pod, Zeroable};
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots, WORKGROUP, download};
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

/// The structs above as `shaders/reduce.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[sluice_engine::layout!(
    "Reduction",
    Reduction { groups, role }
)];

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
}

/// What `shaders/reduce.wgsl` binds, binding i at index i; each pass binds those it
/// uses. dt is the first word of its column.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    Params, Grid, read(CellBegin), read(Acceleration), read(Velocity), read(ViscMax),
    // Per workgroup of `partial`: max |a|^2, max |v|^2, max visc, and 1 if any is not
    // finite.
    buffer("partials", "vec4<f32>", ReadWrite), write(TimeStep),
    uniform("reduction", "Reduction"),
    // The `TimeStepNext` column where the system declares it (Symplectic), else a
    // placeholder the shader does not touch: an own buffer so that Verlet's reduction
    // binds no column it does not declare.
    buffer("dt_next", "f32", ReadWrite)
};

impl ReduceGpu {
    pub fn new(gpu: &GpuContext, role: Role) -> ReduceGpu {
        ReduceGpu {
            partial: Kernel::entry(gpu, "reduce.wgsl", "partial", BINDINGS),
            finish: Kernel::entry(gpu, "reduce.wgsl", "finish", BINDINGS),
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
    /// column of `g`, over `n` particles.
    pub fn dispatch(&self, g: &GpuColumns, n: usize) {
        let groups = (n as u32).div_ceil(WORKGROUP).clamp(1, MAX_GROUPS);
        self.groups.set(groups);
        let reduction = Reduction {
            groups,
            role: self.role as u32,
            _pad: [0; 2],
        };
        self.reduction.set(&g.ctx, 0, &reduction);
        let bind = g.bind(|b| match b {
            Binding::Buffer("partials", ..) => Some(self.partials.as_entire_buffer_binding()),
            Binding::Buffer(..) if self.role == Role::Verlet => Some(g.ctx.placeholder()),
            Binding::Buffer(..) => Some(g.buffer(Field::TimeStepNext).as_entire_buffer_binding()),
            Binding::Uniform(..) => Some(self.reduction.binding(0)),
            _ => None,
        });
        self.partial.dispatch_groups(&g.ctx, groups, &bind);
        self.finish.dispatch_groups(&g.ctx, 1, &bind);
    }
}
