use rayon::prelude::*;

/// Keys per task: one binary search starts each chunk, a merge-like walk fills it.
const CHUNK: usize = 4096;

/// `cell_begin[k]` = number of sorted keys below `k`, for every k (so key k occupies
/// `cell_begin[k]..cell_begin[k + 1]`). A binary search per key would cost
/// nkeys log n, and a 2D tank at fine h has ten keys per particle; walking the keys and
/// the particles together costs nkeys + n.
pub fn tabulate(sorted_keys: &[u32], cell_begin: &mut [u32]) {
    cell_begin
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| {
            let k0 = c * CHUNK;
            let mut i = sorted_keys.partition_point(|&s| (s as usize) < k0);
            for (j, b) in chunk.iter_mut().enumerate() {
                let k = k0 + j;
                while i < sorted_keys.len() && (sorted_keys[i] as usize) < k {
                    i += 1;
                }
                *b = i as u32;
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the definition, with empty cells, repeats, and chunk edges inside runs.
    #[test]
    fn every_key_gets_the_count_below_it() {
        let mut keys: Vec<u32> = (0..20_000u32).map(|i| (i * 7919) % 9_001).collect();
        keys.extend([0, 0, 4095, 4096, 4096, 8191, 8192, 12_287]);
        keys.sort_unstable();
        let nkeys = 13_000;
        let mut got = vec![u32::MAX; nkeys];
        tabulate(&keys, &mut got);
        for (k, &b) in got.iter().enumerate() {
            let want = keys.iter().filter(|&&s| (s as usize) < k).count() as u32;
            assert_eq!(b, want, "key {k}");
        }
    }
}
