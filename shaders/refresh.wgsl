// Refresh, the GPU twin of `systems/src/refresh/system.rs`'s loops. The halo lists are
// indices before the sort (`exchange` picked them then): `invert` maps each back to its
// place now, `pack` copies a column's values at a list's particles into a packed
// buffer for the host to send, and `unpack` writes what a neighbour sent over this
// rank's halo particles, at theirs.

// `count` elements of `width` words; the list's indices are `lists[first..]`, the
// packed values `packed[at..]` (`dst` for `pack`, `src` for `unpack`). For `invert`,
// `count` is the particles.
struct Refreshing {
    count: u32,
    width: u32,
    at: u32,
    first: u32,
}

// Group 0, generated from `BINDINGS` in `systems/src/refresh/gpu.rs`:
#bindings

@compute @workgroup_size(64)
fn invert(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i < refreshing.count) {
        inverse[order[i]] = i;
    }
}

@compute @workgroup_size(64)
fn pack(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if (k >= refreshing.count) {
        return;
    }
    let w = refreshing.width;
    let source = inverse[lists[refreshing.first + k]] * w;
    let target_at = refreshing.at + k * w;
    for (var c = 0u; c < w; c = c + 1u) {
        dst[target_at + c] = src[source + c];
    }
}

@compute @workgroup_size(64)
fn unpack(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if (k >= refreshing.count) {
        return;
    }
    let w = refreshing.width;
    let source = refreshing.at + k * w;
    let target_at = inverse[lists[refreshing.first + k]] * w;
    for (var c = 0u; c < w; c = c + 1u) {
        dst[target_at + c] = src[source + c];
    }
}
