// Picking particles into lists in index order: the passes the GPU twins of the comm
// systems share (`exchange.wgsl`, `migrate.wgsl`), so that only what crosses a cut
// leaves the GPU. The including shader's `classify(i)` sets bit l when particle i
// belongs in list l. `tally` counts each tile's members of each list, `offsets` turns
// the counts into each tile's first slot in its list (and the lists' lengths), `place`
// writes each member's index at its slot, and `pack` copies one column's values at a
// list's indices into a packed buffer. A list holds its particles in index order, as
// the CPU twins' loops pick them, so both twins send the same parcels.

const LISTS: u32 = 3u;
const TILE: u32 = 64u;

// `count` particles in `tiles` tiles of TILE; each list has room for `capacity`.
struct Pick {
    count: u32,
    tiles: u32,
    capacity: u32,
    _pad: u32,
}

// `count` elements of `width` words, at the indices list `list` holds, to `dst` from
// word `at` on.
struct Pack {
    list: u32,
    count: u32,
    width: u32,
    at: u32,
}

var<workgroup> members: array<atomic<u32>, LISTS>;
var<workgroup> partial: array<u32, TILE>;

fn bits_of(i: u32) -> u32 {
    if (i >= pick.count) {
        return 0u;
    }
    return classify(i);
}

// The inclusive prefix sum of `v` over the workgroup (Hillis-Steele) and the
// workgroup's total; every thread of the workgroup calls it.
fn prefix(li: u32, v: u32) -> vec2<u32> {
    partial[li] = v;
    workgroupBarrier();
    for (var d = 1u; d < TILE; d = d << 1u) {
        var add = 0u;
        if (li >= d) {
            add = partial[li - d];
        }
        workgroupBarrier();
        partial[li] = partial[li] + add;
        workgroupBarrier();
    }
    let sums = vec2<u32>(partial[li], partial[TILE - 1u]);
    workgroupBarrier();
    return sums;
}

@compute @workgroup_size(64)
fn tally(@builtin(workgroup_id) tile: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    if (li < LISTS) {
        atomicStore(&members[li], 0u);
    }
    workgroupBarrier();
    let bits = bits_of(tile.x * TILE + li);
    for (var l = 0u; l < LISTS; l = l + 1u) {
        if ((bits & (1u << l)) != 0u) {
            atomicAdd(&members[l], 1u);
        }
    }
    workgroupBarrier();
    if (li < LISTS) {
        tiles[li * pick.tiles + tile.x] = atomicLoad(&members[li]);
    }
}

// One workgroup walks every tile: the tiles number the particles over 64, a few
// thousand to a few hundred thousand, and a pass of it is far shorter than the sweep.
@compute @workgroup_size(64)
fn offsets(@builtin(local_invocation_index) li: u32) {
    for (var l = 0u; l < LISTS; l = l + 1u) {
        var base = 0u;
        for (var start = 0u; start < pick.tiles; start = start + TILE) {
            let t = start + li;
            var v = 0u;
            if (t < pick.tiles) {
                v = tiles[l * pick.tiles + t];
            }
            let sums = prefix(li, v);
            if (t < pick.tiles) {
                tiles[l * pick.tiles + t] = base + sums.x - v;
            }
            base = base + sums.y;
        }
        if (li == 0u) {
            totals[l] = base;
        }
    }
}

@compute @workgroup_size(64)
fn place(@builtin(workgroup_id) tile: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let i = tile.x * TILE + li;
    let bits = bits_of(i);
    for (var l = 0u; l < LISTS; l = l + 1u) {
        let member = (bits >> l) & 1u;
        let sums = prefix(li, member);
        if (member == 1u) {
            lists[l * pick.capacity + tiles[l * pick.tiles + tile.x] + sums.x - 1u] = i;
        }
    }
}

@compute @workgroup_size(64)
fn pack(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if (k >= packing.count) {
        return;
    }
    let source = lists[packing.list * pick.capacity + k] * packing.width;
    let target_at = packing.at + k * packing.width;
    for (var c = 0u; c < packing.width; c = c + 1u) {
        dst[target_at + c] = src[source + c];
    }
}
