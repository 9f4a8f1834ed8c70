// The dynamic boundary's continuity, the GPU twin of `systems/src/confine/cpu.rs`: the
// density rate of every boundary particle from its fluid neighbours, one thread per
// particle, in the same order as the CPU.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"
#include "common/counters.wgsl"

// `halo_from`: `interact.wgsl`'s `Sweep::halo_from`, the halo's bound on one rank of a
// distributed run (0xffffffff in one process, where `halo_order` is a placeholder).
struct Halo {
    halo_from: u32,
    _pad1: u32,
    _pad2: u32,
    _pad3: u32,
}

// Group 0, generated from `BINDINGS` in `systems/src/confine/gpu.rs`:
#bindings

var<workgroup> group_pairs: atomic<u32>;

// Pairs are summed per workgroup, then added once to the step's counter; every thread
// reaches the barrier, so none returns early.
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let boundary = boundary_range();
    let a = boundary.x + id.x;
    if (a < boundary.y) {
        if (halo.halo_from != 0xffffffffu && halo_order[a] >= halo.halo_from) {
            drho[a] = 0.0;
        } else {
            atomicAdd(&group_pairs, confine(a));
        }
    }
    workgroupBarrier();
    if (li == 0u) {
        // Most workgroups past the boundary's range have nothing to add.
        let n = atomicLoad(&group_pairs);
        if (n != 0u) {
            count_pairs(n);
        }
    }
}

// Rates of boundary particle `a`; returns its pairs (its fluid neighbours).
fn confine(a: u32) -> u32 {
    let p = params;
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let pa = pos_of(a);
    let va = vel_of(a);
    let block = block_around(key[a]);

    var d = 0.0;
    var n = 0u;
    // Fluid rows only (keys ncells..2 ncells), z outermost, as the CPU: both ends of a
    // boundary-boundary pair are fixed, so v_ab = 0.
    for (var z = block.z0; z <= block.z1; z = z + 1u) {
        for (var y = block.y0; y <= block.y1; y = y + 1u) {
            let row = block_row(block, grid.ncells, y, z);
            for (var b = row.x; b < row.y; b = b + 1u) {
                let dr = pa - pos_of(b);
                let r2 = dot(dr, dr);
                if (!(r2 < four_h2)) {
                    continue;
                }
                n = n + 1u;
                let grad = dr * kernel_gradient_factor(p, sqrt(r2) * inv_h);
                let vab = va - vel_of(b);
                d = d + p.mass * dot(vab, grad);
            }
        }
    }
    drho[a] = d;
    return n;
}
