// Sort by cell, the GPU twin of `systems/src/sort/cpu.rs`: a stable LSD radix sort of
// the keys, 8 bits a pass, whose index output is the CPU's permutation exactly (a
// stable sort of the keys has one answer). A pass is five dispatches:
//   count        a workgroup per tile of TILE keys: its digit histogram, stored
//                digit-major, `hist[digit * tiles + tile]`;
//   scan_reduce  the sum of every BLOCK entries of `hist`;
//   scan_blocks  one workgroup: the exclusive scan of those sums, in chunks;
//   scan_down    the exclusive scan of `hist` itself, which makes `hist[d * tiles + t]`
//                the first slot of tile t's keys of digit d;
//   scatter      a workgroup per tile: each key goes to that slot plus the number of
//                keys of its digit before it in the tile (which keeps the sort stable).
// Then `by_id`, once: each key's run ordered by particle id, as the CPU orders it.
// No subgroup operations: their size differs between adapters.
// Each entry point binds only its own variables, from binding 0 up, in the order the
// host passes the buffers (`systems/src/sort/gpu.rs`).

// `Radix` in `systems/src/sort/gpu.rs`.
struct Radix {
    // Keys to sort.
    count: u32,
    // Tiles of TILE keys (the last one partial).
    tiles: u32,
    // The digit of this pass: `(key >> shift) & DIGIT_MASK`.
    shift: u32,
    // FIRST: the input order is the identity (no index buffer to read);
    // WRITE_KEYS: a later pass needs the keys in this pass's order.
    flags: u32,
    // Entries of the histogram (RADIX * tiles) and blocks of BLOCK of them.
    len: u32,
    blocks: u32,
    // The key `by_id` leaves in radix order (the excluded particles').
    skip: u32,
    _pad: u32,
}

const TILE: u32 = 256u;
const RADIX: u32 = 256u;
const DIGIT_MASK: u32 = 255u;
// Histogram entries a scan workgroup covers: four per thread.
const BLOCK: u32 = 1024u;
const FIRST: u32 = 1u;
const WRITE_KEYS: u32 = 2u;

// Group 0, generated from `BINDINGS` in `systems/src/sort/gpu.rs`:
#bindings

// Inclusive sums of the thread totals in `exclusive_in_workgroup`.
var<workgroup> partial: array<u32, 256>;

// The exclusive prefix of `v` over the workgroup's 256 threads (Hillis-Steele); the
// workgroup's total is `partial[255]` until the next call.
fn exclusive_in_workgroup(v: u32, lid: u32) -> u32 {
    // The previous call's readers are done before its sums are overwritten.
    workgroupBarrier();
    partial[lid] = v;
    workgroupBarrier();
    for (var o = 1u; o < 256u; o = o * 2u) {
        var t = 0u;
        if (lid >= o) {
            t = partial[lid - o];
        }
        workgroupBarrier();
        partial[lid] = partial[lid] + t;
        workgroupBarrier();
    }
    return partial[lid] - v;
}

// ---- count ----

var<workgroup> tile_counts: array<atomic<u32>, 256>;

@compute @workgroup_size(256)
fn count(
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    atomicStore(&tile_counts[lid], 0u);
    workgroupBarrier();
    let i = wid.x * TILE + lid;
    if (i < radix.count) {
        atomicAdd(&tile_counts[(keys_in[i] >> radix.shift) & DIGIT_MASK], 1u);
    }
    workgroupBarrier();
    hist[lid * radix.tiles + wid.x] = atomicLoad(&tile_counts[lid]);
}

// ---- scan_reduce ----

@compute @workgroup_size(256)
fn scan_reduce(
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let base = wid.x * BLOCK + 4u * lid;
    var s = 0u;
    for (var j = 0u; j < 4u; j = j + 1u) {
        if (base + j < radix.len) {
            s = s + hist[base + j];
        }
    }
    exclusive_in_workgroup(s, lid);
    if (lid == 0u) {
        sums[wid.x] = partial[255];
    }
}

// ---- scan_blocks ----

@compute @workgroup_size(256)
fn scan_blocks(@builtin(local_invocation_index) lid: u32) {
    var carry = 0u;
    let chunks = (radix.blocks + BLOCK - 1u) / BLOCK;
    for (var c = 0u; c < chunks; c = c + 1u) {
        let base = c * BLOCK + 4u * lid;
        var v = array<u32, 4>(0u, 0u, 0u, 0u);
        var s = 0u;
        for (var j = 0u; j < 4u; j = j + 1u) {
            if (base + j < radix.blocks) {
                v[j] = sums[base + j];
            }
            s = s + v[j];
        }
        var run = carry + exclusive_in_workgroup(s, lid);
        for (var j = 0u; j < 4u; j = j + 1u) {
            if (base + j < radix.blocks) {
                sums[base + j] = run;
            }
            run = run + v[j];
        }
        carry = carry + partial[255];
    }
}

// ---- scan_down ----

@compute @workgroup_size(256)
fn scan_down(
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let base = wid.x * BLOCK + 4u * lid;
    var v = array<u32, 4>(0u, 0u, 0u, 0u);
    var s = 0u;
    for (var j = 0u; j < 4u; j = j + 1u) {
        if (base + j < radix.len) {
            v[j] = hist[base + j];
        }
        s = s + v[j];
    }
    var run = sums[wid.x] + exclusive_in_workgroup(s, lid);
    for (var j = 0u; j < 4u; j = j + 1u) {
        if (base + j < radix.len) {
            hist[base + j] = run;
        }
        run = run + v[j];
    }
}

// ---- scatter ----

// Bit `t % 32` of word `digit * WORDS + t / 32` is set when the tile's key t has that
// digit: a key's rank among the tile's keys of its digit is then the population count
// of the bits below its own, a few words' worth. The atomics only set bits, so the
// order the threads reach them in does not matter.
const WORDS: u32 = TILE / 32u;
var<workgroup> digit_bits: array<atomic<u32>, RADIX * WORDS>;

@compute @workgroup_size(256)
fn scatter(
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    for (var w = lid; w < RADIX * WORDS; w = w + TILE) {
        atomicStore(&digit_bits[w], 0u);
    }
    workgroupBarrier();
    let i = wid.x * TILE + lid;
    let live = i < radix.count;
    var key = 0u;
    var digit = 0u;
    if (live) {
        key = keys_in[i];
        digit = (key >> radix.shift) & DIGIT_MASK;
        atomicOr(&digit_bits[digit * WORDS + lid / 32u], 1u << (lid % 32u));
    }
    workgroupBarrier();
    if (!live) {
        return;
    }
    let below = (1u << (lid % 32u)) - 1u;
    var rank = countOneBits(atomicLoad(&digit_bits[digit * WORDS + lid / 32u]) & below);
    for (var w = 0u; w < lid / 32u; w = w + 1u) {
        rank = rank + countOneBits(atomicLoad(&digit_bits[digit * WORDS + w]));
    }
    let slot = hist[digit * radix.tiles + wid.x] + rank;
    var index = i;
    if ((radix.flags & FIRST) == 0u) {
        index = index_in[i];
    }
    index_out[slot] = index;
    if ((radix.flags & WRITE_KEYS) != 0u) {
        keys_out[slot] = key;
    }
}

// Within a key, by id: the particle at sorted position i goes to its key's first slot
// plus the number of that key's particles with a smaller id (ids are unique), so the
// order depends on the particles alone, as the CPU's sort of each run. The runs are a
// few particles. The skipped key (the excluded particles') keeps the radix order.
@compute @workgroup_size(256)
fn by_id(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= radix.count) {
        return;
    }
    let key = keys_in[i];
    let index = index_in[i];
    if (key == radix.skip) {
        index_out[i] = index;
        return;
    }
    var first = i;
    while (first > 0u && keys_in[first - 1u] == key) {
        first = first - 1u;
    }
    let own = id[index];
    var rank = 0u;
    for (var j = first; j < radix.count && keys_in[j] == key; j = j + 1u) {
        if (id[index_in[j]] < own) {
            rank = rank + 1u;
        }
    }
    index_out[first + rank] = index;
}
