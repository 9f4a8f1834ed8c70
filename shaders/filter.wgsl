// The Shepard density filter, the GPU twin of `systems/src/filter/cpu.rs`, in two passes:
// `gather` computes every fluid particle's filtered density from its fluid neighbours
// (self included, in the CPU's order) into `filtered`, and its pressure; `store` then
// copies the densities into `rho`. Writing `rho` in the first pass would let a thread
// read a neighbour's already filtered density.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"

// Group 0, generated from `BINDINGS` in `systems/src/filter/gpu.rs`:
#bindings

@compute @workgroup_size(64)
fn gather(@builtin(global_invocation_id) id: vec3<u32>) {
    let fluid = fluid_range();
    let a = fluid.x + id.x;
    if (a >= fluid.y) {
        return;
    }
    let p = params;
    let four_h2 = 4.0 * p.h * p.h;
    let pa = pos_of(a);
    let block = block_around(key[a]);
    var num = 0.0;
    var den = 0.0;
    // Fluid rows only (keys ncells..2 ncells), z outermost, as the CPU.
    for (var z = block.z0; z <= block.z1; z = z + 1u) {
        for (var y = block.y0; y <= block.y1; y = y + 1u) {
            let row = block_row(block, grid.ncells, y, z);
            for (var b = row.x; b < row.y; b = b + 1u) {
                let dr = pa - pos_of(b);
                let r2 = dot(dr, dr);
                if (!(r2 < four_h2)) {
                    continue;
                }
                let w = kernel_value(p, sqrt(r2) / p.h);
                num = num + w;
                den = den + w / rho[b];
            }
        }
    }
    // The mass is common to every term and cancels.
    let filtered_rho = num / den;
    filtered[a] = filtered_rho;
    press[a] = pressure(p, filtered_rho);
}

@compute @workgroup_size(64)
fn store(@builtin(global_invocation_id) id: vec3<u32>) {
    let fluid = fluid_range();
    let a = fluid.x + id.x;
    if (a < fluid.y) {
        rho[a] = filtered[a];
    }
}
