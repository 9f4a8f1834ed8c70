// Adding to the step's 64-bit pair count, two u32 words in `Counters`. Each add that
// wraps the low word (its old value plus `n` past 2^32 - 1) carries one into the high
// word; atomics order the adds, so the carries sum to the wraps whatever the order.
fn count_pairs(n: u32) {
    let old = atomicAdd(&counters.pairs_lo, n);
    if (old > 0xffffffffu - n) {
        atomicAdd(&counters.pairs_hi, 1u);
    }
}
