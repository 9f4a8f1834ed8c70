/// Stable counting sort of `keys` (all `< nkeys`): `order[i]` is the old index of the
/// particle that goes to sorted position `i`. Stability keeps equal keys in their old
/// order, so the permutation is unique and the GPU's radix sort must reproduce it.
///
/// Serial: the histogram of ~10^5 keys into ~10^4 buckets takes well under a
/// millisecond, far below the interaction's cost.
pub fn sort(keys: &[u32], nkeys: u32, counts: &mut Vec<u32>, order: &mut Vec<u32>) {
    counts.clear();
    counts.resize(nkeys as usize, 0);
    for &k in keys {
        counts[k as usize] += 1;
    }
    let mut next = 0u32;
    for c in counts.iter_mut() {
        let n = *c;
        *c = next;
        next += n;
    }
    order.clear();
    order.resize(keys.len(), 0);
    for (i, &k) in keys.iter().enumerate() {
        let slot = &mut counts[k as usize];
        order[*slot as usize] = i as u32;
        *slot += 1;
    }
}
