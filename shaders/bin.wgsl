// Cell binning, the GPU twin of `systems/src/bin/cpu.rs`: the sort key of every
// particle from its cell and kind (boundary: cell, fluid: ncells + cell, excluded:
// 2 ncells).
#include "common/params.wgsl"

// Group 0, generated from `BINDINGS` in `systems/src/bin/gpu.rs`:
#bindings

fn coord(x: f32, origin: f32, n: u32) -> u32 {
    // As the CPU: a product, not a division (WGSL's division is not correctly
    // rounded), truncated and clamped into the grid.
    let c = max((x - origin) * grid.inv_cell, 0.0);
    return min(u32(c), n - 1u);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= grid.count) {
        return;
    }
    let p = pos_of(i);
    let c = vec3<u32>(
        coord(p.x, grid.origin.x, grid.dims.x),
        coord(p.y, grid.origin.y, grid.dims.y),
        coord(p.z, grid.origin.z, grid.dims.z),
    );
    let cell = c.x + grid.dims.x * (c.y + grid.dims.y * c.z);
    let k = kind[i];
    if (k == KIND_BOUNDARY) {
        key[i] = cell;
    } else if (k == KIND_FLUID) {
        key[i] = grid.ncells + cell;
    } else {
        key[i] = 2u * grid.ncells;
    }
}
