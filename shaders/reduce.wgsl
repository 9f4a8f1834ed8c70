// dt reduction, the GPU twin of `systems/src/reduce/cpu.rs`: the largest |dv/dt| and |v|
// over fluid particles and |v.r|/(r^2 + eta^2) over the particles' pairs, then the
// variable time step (PHYSICS.md, "Variable time step"), clamped below by dt_min.
// Two passes: `partial` reduces a strided share of the particles per workgroup,
// `finish` (one workgroup) reduces the partials and writes dt; with Symplectic it also
// keeps the next step's dt (`reduction.role`, as `Role` in `systems/src/reduce/system.rs`).
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"

// Group 0, generated from `BINDINGS` in `systems/src/reduce/gpu.rs`:
#bindings

var<workgroup> shared_max: array<vec4<f32>, 64>;

fn merge(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(max(a.xyz, b.xyz), max(a.w, b.w));
}

// Leaves the maximum of the workgroup's 64 entries in shared_max[0].
fn reduce_group(li: u32) {
    for (var stride = 32u; stride > 0u; stride = stride >> 1u) {
        workgroupBarrier();
        if (li < stride) {
            shared_max[li] = merge(shared_max[li], shared_max[li + stride]);
        }
    }
    workgroupBarrier();
}

@compute @workgroup_size(64)
fn partial(
    @builtin(global_invocation_id) id: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let fluid = fluid_range();
    var m = vec4<f32>(0.0);
    for (var i = fluid.x + id.x; i < fluid.y; i = i + 64u * groups.x) {
        let v = visc_max[i];
        let a = acc_of(i);
        let u = vel_of(i);
        let a2 = dot(a, a);
        let v2 = dot(u, u);
        let broken = not_finite(v) || not_finite(a2) || not_finite(v2);
        m = merge(m, vec4<f32>(a2, v2, v, select(0.0, 1.0, broken)));
    }
    shared_max[li] = m;
    reduce_group(li);
    if (li == 0u) {
        partials[wg.x] = shared_max[0];
    }
}

struct Reduction {
    groups: u32,
    // 0: Verlet, 1: Symplectic's predictor, 2: its corrector.
    role: u32,
    _pad1: u32,
    _pad2: u32,
}

@compute @workgroup_size(64)
fn finish(@builtin(local_invocation_index) li: u32) {
    var m = vec4<f32>(0.0);
    for (var g = li; g < reduction.groups; g = g + 64u) {
        m = merge(m, partials[g]);
    }
    shared_max[li] = m;
    reduce_group(li);
    if (li != 0u) {
        return;
    }
    let r = shared_max[0];
    let p = params;
    let max_acc = sqrt(r.x);
    // sqrt(h / 0) is infinite on the CPU: the force term then never limits dt.
    var dt_f = 3.4e38;
    if (max_acc > 0.0) {
        dt_f = sqrt(p.h / max_acc);
    }
    let dt_cv = p.h / (max(p.c0, 10.0 * sqrt(r.y)) + p.h * r.z);
    let allowed = p.cfl * min(dt_f, dt_cv);
    // A NaN for the host, which then finds the particle at fault.
    let nan = bitcast<f32>(0x7fc00000u);
    if (reduction.role == 2u) {
        if (r.w != 0.0) {
            dt[0] = nan;
        } else {
            dt_next[0] = min(dt_next[0], allowed);
        }
        return;
    }
    var next = allowed;
    if (reduction.role == 1u) {
        next = dt_next[0];
        dt_next[0] = allowed;
        // Where `unclamped_dt` finds this step's dt before its clamp.
        partials[arrayLength(&partials) - 1u].x = next;
    }
    if (next < p.dt_min) {
        next = p.dt_min;
    }
    if (r.w != 0.0) {
        next = nan;
    }
    dt[0] = next;
}
