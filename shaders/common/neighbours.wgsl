// The cells around a particle's cell that can hold its neighbours: the twin of
// `systems/src/neighbours.rs`. The including shader binds `grid: Grid` and
// `cell_begin: array<u32>` (first sorted index of every key, `nkeys + 1` entries).
#include "common/params.wgsl"
#include "common/physics.wgsl"

// The block of cells (2 reach + 1 a side, clipped to the grid) around a cell.
struct Block {
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
    z0: u32,
    z1: u32,
}

fn block_lo(c: u32) -> u32 {
    return select(c - grid.reach, 0u, c < grid.reach);
}

fn block_hi(c: u32, n: u32) -> u32 {
    return min(c + grid.reach, n - 1u);
}

// The block around the cell of a particle with sort key `key`.
fn block_around(key: u32) -> Block {
    let cell = key % grid.ncells;
    let cx = cell % grid.dims.x;
    let cy = (cell / grid.dims.x) % grid.dims.y;
    let cz = cell / grid.dims.x / grid.dims.y;
    return Block(
        block_lo(cx), block_hi(cx, grid.dims.x),
        block_lo(cy), block_hi(cy, grid.dims.y),
        block_lo(cz), block_hi(cz, grid.dims.z),
    );
}

// Sorted indices (start, end) of the row (y, z) of the block, among the particles whose
// keys are `offset + cell` (0: boundary, ncells: fluid). The row is contiguous because
// keys run x fastest.
fn block_row(b: Block, offset: u32, y: u32, z: u32) -> vec2<u32> {
    let row = offset + grid.dims.x * (y + grid.dims.y * z);
    return vec2<u32>(cell_begin[row + b.x0], cell_begin[row + b.x1 + 1u]);
}

// Sorted indices of the boundary particles, then the fluid ones: `tabulate`'s table
// holds them, so a GPU step needs no particle count from the host.
fn boundary_range() -> vec2<u32> {
    return vec2<u32>(0u, cell_begin[grid.ncells]);
}

fn fluid_range() -> vec2<u32> {
    return vec2<u32>(cell_begin[grid.ncells], cell_begin[2u * grid.ncells]);
}

// Whether particle `i` (boundary or fluid) takes a step of `step_dt`: it is one of the
// particles and dt is finite. A non-finite dt stops the run at the end of the step
// (`reduce`); the update leaves the state as it was, so that the host's search finds
// the particle at fault, not everyone.
fn takes_step(i: u32, step_dt: f32) -> bool {
    return i < fluid_range().y && !not_finite(step_dt);
}
