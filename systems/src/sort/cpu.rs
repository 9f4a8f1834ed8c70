/// Sort by cell, then by id within a cell: `order[i]` is the old index of the particle
/// that goes to sorted position `i`. `(key, id)` is unique, so the permutation depends on
/// the particles alone, not on the order they came in: a rank of a distributed run,
/// whose columns hold its own particles and a halo in an order of its own, finds a
/// cell's particles in the same order as one process does, and so sums their pairs in
/// the same order. The GPU's sort must reproduce it.
///
/// A stable counting sort by key, then each key's run sorted by id: the runs are a few
/// particles, almost always in order already from the step before. The last key (the
/// excluded particles', `Grid::nkeys`) keeps the counting sort's order: they are
/// dropped.
///
/// Serial: the histogram of ~10^5 keys into ~10^4 buckets takes well under a
/// millisecond, far below the interaction's cost.
pub fn sort(keys: &[u32], ids: &[u32], nkeys: u32, counts: &mut Vec<u32>, order: &mut Vec<u32>) {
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
    // `counts[k]` is now the end of key k's run.
    let mut start = 0;
    for &end in &counts[..counts.len().saturating_sub(1)] {
        let run = &mut order[start..end as usize];
        if run.len() > 1 && !run.is_sorted_by_key(|&i| ids[i as usize]) {
            run.sort_unstable_by_key(|&i| ids[i as usize]);
        }
        start = end as usize;
    }
}

#[cfg(test)]
mod tests {
    use super::sort;

    /// The sorted (key, id) sequence of `keys` and `ids` taken in `input` order.
    fn sorted(keys: &[u32], ids: &[u32], input: &[usize], nkeys: u32) -> Vec<(u32, u32)> {
        let k: Vec<u32> = input.iter().map(|&i| keys[i]).collect();
        let d: Vec<u32> = input.iter().map(|&i| ids[i]).collect();
        let (mut counts, mut order) = (Vec::new(), Vec::new());
        sort(&k, &d, nkeys, &mut counts, &mut order);
        order
            .iter()
            .map(|&o| (k[o as usize], d[o as usize]))
            .collect()
    }

    #[test]
    fn particles_sort_by_key_then_id_whatever_order_they_come_in() {
        let nkeys = 7;
        let keys: Vec<u32> = (0..60u32).map(|i| (i * 5 + i / 7) % nkeys).collect();
        let ids: Vec<u32> = (0..60u32).map(|i| (i * 37) % 61).collect();
        let forward: Vec<usize> = (0..60).collect();
        let reversed: Vec<usize> = (0..60).rev().collect();
        let scrambled: Vec<usize> = (0..60).map(|i| (i * 13) % 60).collect();
        let last = nkeys - 1;
        let kept = |input: &[usize]| -> Vec<(u32, u32)> {
            let mut s = sorted(&keys, &ids, input, nkeys);
            s.retain(|(k, _)| *k != last);
            s
        };
        assert_eq!(kept(&reversed), kept(&forward));
        assert_eq!(kept(&scrambled), kept(&forward));
        let want = sorted(&keys, &ids, &forward, nkeys);
        for w in want.windows(2) {
            assert!(w[0].0 <= w[1].0, "{want:?}");
            if w[0].0 == w[1].0 && w[0].0 != last {
                assert!(w[0].1 < w[1].1, "{want:?}");
            }
        }
        // The last key's run (the excluded particles') keeps the input order.
        let tail = |input: &[usize]| -> Vec<u32> {
            sorted(&keys, &ids, input, nkeys)
                .into_iter()
                .filter(|(k, _)| *k == last)
                .map(|(_, id)| id)
                .collect()
        };
        let input_order: Vec<u32> = reversed
            .iter()
            .filter(|&&i| keys[i] == last)
            .map(|&i| ids[i])
            .collect();
        assert_eq!(tail(&reversed), input_order);
    }
}
