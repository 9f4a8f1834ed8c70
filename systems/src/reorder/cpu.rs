use rayon::prelude::*;

/// `column[i] = old column[order[i]]`, through `scratch`, which then holds the old data.
pub fn permute<T: Copy + Send + Sync>(column: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    gather(column, order, scratch);
    std::mem::swap(column, scratch);
}

/// As `permute`, for a column that cannot be swapped out (copies back).
pub fn permute_slice<T: Copy + Send + Sync>(column: &mut [T], order: &[u32], scratch: &mut Vec<T>) {
    gather(column, order, scratch);
    column.copy_from_slice(scratch);
}

fn gather<T: Copy + Send + Sync>(column: &[T], order: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.par_extend(order.par_iter().map(|&o| column[o as usize]));
}
