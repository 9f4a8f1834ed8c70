// Exclusion, the GPU twin of `systems/src/exclude/cpu.rs`: marks the fluid particles that
// left the domain, left the density range or went non-finite, and counts them (and any
// boundary particle whose density is not finite) in the step's counters. The host reads
// the counts with dt and, only when one is not zero, fetches the columns to log who and
// why.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"

// Group 0, generated from `BINDINGS` in `systems/src/exclude/gpu.rs`:
#bindings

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
    let r = pos_of(i);
    let v = vel_of(i);
    let broken = not_finite(r.x) || not_finite(r.y) || not_finite(r.z) || not_finite(v.x) || not_finite(v.y) || not_finite(v.z) || not_finite(d);
    let outside = any(r < params.domain_min.xyz) || any(r > params.domain_max.xyz);
    let out_of_range = d < params.rho_min || d > params.rho_max;
    if (broken || outside || out_of_range) {
        kind[i] = KIND_EXCLUDED;
        atomicAdd(&counters.excluded, 1u);
    }
}
