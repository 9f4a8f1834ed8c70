// Cell begin, the GPU twin of `systems/src/tabulate/cpu.rs`: one thread per key k in
// 0..=nkeys, `cell_begin[k]` = the number of sorted keys below k, by the same lower-bound
// binary search as the CPU's `partition_point` (on sorted keys the answer is unique).

// `Table` in `systems/src/tabulate/gpu.rs`.
struct Table {
    // Sorted keys.
    count: u32,
    // Entries of `cell_begin` (nkeys + 1).
    entries: u32,
    _pad0: u32,
    _pad1: u32,
}

// Group 0, generated from `BINDINGS` in `systems/src/tabulate/gpu.rs`:
#bindings

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if (k >= table.entries) {
        return;
    }
    var lo = 0u;
    var hi = table.count;
    while (lo < hi) {
        let mid = lo + (hi - lo) / 2u;
        if (key[mid] < k) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    cell_begin[k] = lo;
}
