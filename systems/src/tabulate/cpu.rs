use rayon::prelude::*;

/// `cell_begin[k]` = number of sorted keys below `k`, for every k (so key k occupies
/// `cell_begin[k]..cell_begin[k + 1]`).
pub fn tabulate(sorted_keys: &[u32], cell_begin: &mut [u32]) {
    cell_begin
        .par_iter_mut()
        .enumerate()
        .for_each(|(k, b)| *b = sorted_keys.partition_point(|&s| (s as usize) < k) as u32);
}
