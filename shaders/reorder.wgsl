// Reorder, the GPU twin of `systems/src/reorder/cpu.rs`: gathers one particle column
// through the sort's permutation, `dst[i] = src[order[i]]`, for elements of `width`
// 32-bit words (3 for vectors, 1 for scalars, kinds and ids).

struct Gather {
    count: u32,
    width: u32,
    _pad0: u32,
    _pad1: u32,
}

// Group 0, generated from `BINDINGS` in `systems/src/reorder/gpu.rs`:
#bindings

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= gather.count) {
        return;
    }
    let source = order[i] * gather.width;
    let to = i * gather.width;
    for (var c = 0u; c < gather.width; c = c + 1u) {
        dst[to + c] = src[source + c];
    }
}
