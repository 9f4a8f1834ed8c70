// The no-penetration correction of mDBC, the GPU twin of `systems/src/deflect/cpu.rs`:
// for each fluid particle, the per-axis velocity change that reflects its motion towards
// the first layer of a wall within REACH dp (0 on an axis without one); one thread per
// particle, the same operations in the same order as the CPU.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"

// Group 0, generated from `BINDINGS` in `systems/src/deflect/gpu.rs`:
#bindings

// `REACH`, `FIRST_LAYER`, `CLOSING` and `AXIS` of the CPU twin.
const REACH: f32 = 1.25;
const FIRST_LAYER: f32 = 1.75;
const CLOSING: f32 = 0.75;
const AXIS: f32 = 0.001;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let a = id.x;
    let fluid = fluid_range();
    if (a < fluid.x || a >= fluid.y) {
        return;
    }
    let dp = params.dp;
    let reach2 = (REACH * dp) * (REACH * dp);
    let pa = pos_of(a);
    let va = vel_of(a);
    var count = vec3<f32>(0.0);
    var sum = vec3<f32>(0.0);
    let block = block_around(key[a]);
    // Boundary rows only (keys 0..ncells), z outermost, as the CPU.
    for (var z = block.z0; z <= block.z1; z = z + 1u) {
        for (var y = block.y0; y <= block.y1; y = y + 1u) {
            let row = block_row(block, 0u, y, z);
            for (var b = row.x; b < row.y; b = b + 1u) {
                let dr = pa - pos_of(b);
                let r2 = dot(dr, dr);
                if (!(r2 < reach2)) {
                    continue;
                }
                let offset = ghost_of(b);
                let norm = length(offset);
                if (!(norm > 0.0 && norm < FIRST_LAYER * dp)) {
                    continue;
                }
                let n = offset / norm;
                if (dot(n, dr) >= CLOSING * norm) {
                    continue;
                }
                let dv = va - vel_of(b);
                for (var k = 0u; k < 3u; k = k + 1u) {
                    if (abs(n[k]) > AXIS * dp && dv[k] * n[k] < 0.0) {
                        let ratio = max(abs(dr[k] / n[k]), 0.25);
                        count[k] = count[k] + 1.0;
                        sum[k] = sum[k] - (3.0 - 4.0 * ratio) * dv[k] * n[k] * n[k];
                    }
                }
            }
        }
    }
    let on = count > vec3<f32>(0.0);
    set_deflection(a, select(vec3<f32>(0.0), sum / max(count, vec3<f32>(1.0)), on));
}
