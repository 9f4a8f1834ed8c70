// Migrate, the GPU twin of `systems/src/migrate/system.rs`'s loop: sorts each particle
// into the list of those that stay (0), go to the rank below (1) or above (2), or none:
// the halo `exchange` appended (told by its index before the sort, `order`, against
// the owned count) and the particles a reorder moved past the live end are dropped.
// `common/pick.wgsl` then packs the leavers for the host to send and compacts every
// column to the particles that stay, on the GPU.
#include "common/params.wgsl"

// `owned`: `Link::owned`, the count before `exchange` appended the halo. A particle
// below `lower` (with `low`) belongs to a rank below, one at or above `upper` (with
// `high`) to a rank above, as `Decomposition::owner` tells.
struct Slab {
    axis: u32,
    owned: u32,
    low: u32,
    high: u32,
    lower: f32,
    upper: f32,
    _pad1: f32,
    _pad2: f32,
}

// Group 0, generated from `BINDINGS` in `systems/src/migrate/gpu.rs`:
#bindings

#include "common/pick.wgsl"

fn classify(i: u32) -> u32 {
    if (i >= cell_begin[2u * grid.ncells] || order[i] >= slab.owned) {
        return 0u;
    }
    if (kind[i] == KIND_EXCLUDED) {
        return 1u;
    }
    let x = pos[3u * i + slab.axis];
    if (slab.low != 0u && x < slab.lower) {
        return 2u;
    }
    if (slab.high != 0u && x >= slab.upper) {
        return 4u;
    }
    return 1u;
}
