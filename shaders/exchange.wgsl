// Exchange, the GPU twin of `systems/src/exchange/system.rs`'s loop: picks the
// particles within the halo width of each cut (list 0 for the rank below, 1 for the
// rank above), which `common/pick.wgsl` packs for the host to send; nothing else of the
// columns leaves the GPU.
#include "common/params.wgsl"

// The halo bands, as `Decomposition::halo_out` tests them: a particle goes down if
// `low` and its coordinate along `axis` is under `below` (the slab's lower bound plus
// the halo width, summed on the host as the CPU twin sums it), up if `high` and it is
// at or over `above`.
struct Band {
    axis: u32,
    low: u32,
    high: u32,
    _pad: u32,
    below: f32,
    above: f32,
    _pad1: f32,
    _pad2: f32,
}

// Group 0, generated from `BINDINGS` in `systems/src/exchange/gpu.rs`:
#bindings

#include "common/pick.wgsl"

fn classify(i: u32) -> u32 {
    if (kind[i] == KIND_EXCLUDED) {
        return 0u;
    }
    let x = pos[3u * i + band.axis];
    var bits = 0u;
    if (band.low != 0u && x < band.below) {
        bits = bits | 1u;
    }
    if (band.high != 0u && x >= band.above) {
        bits = bits | 2u;
    }
    return bits;
}
