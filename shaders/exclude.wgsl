// Exclusion, the GPU twin of `systems/src/exclude/cpu.rs`: marks the fluid particles that
// left the domain, left the density range or went non-finite, and counts them (and any
// boundary particle whose density is not finite) in the step's counters. The host reads
// the counts with dt and, only when one is not zero, fetches the columns to log who and
// why.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<uniform> grid: Grid;
@group(0) @binding(2) var<storage, read> cell_begin: array<u32>;
@group(0) @binding(3) var<storage, read> pos: array<f32>;
@group(0) @binding(4) var<storage, read> vel: array<f32>;
@group(0) @binding(5) var<storage, read> rho: array<f32>;
@group(0) @binding(6) var<storage, read_write> kind: array<u32>;
@group(0) @binding(7) var<storage, read_write> counters: Counters;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    let fluid = fluid_range();
    if (i >= fluid.y) {
        return;
    }
    let d = rho[i];
    if (i < fluid.x) {
        if (not_finite(d)) {
            atomicAdd(&counters.bad_boundary, 1u);
        }
        return;
    }
    let j = 3u * i;
    let r = vec3<f32>(pos[j], pos[j + 1u], pos[j + 2u]);
    let v = vec3<f32>(vel[j], vel[j + 1u], vel[j + 2u]);
    let broken = not_finite(r.x) || not_finite(r.y) || not_finite(r.z) || not_finite(v.x) || not_finite(v.y) || not_finite(v.z) || not_finite(d);
    let outside = any(r < params.domain_min.xyz) || any(r > params.domain_max.xyz);
    let out_of_range = d < params.rho_min || d > params.rho_max;
    if (broken || outside || out_of_range) {
        kind[i] = KIND_EXCLUDED;
        atomicAdd(&counters.excluded, 1u);
    }
}
