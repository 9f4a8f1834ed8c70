//! Visiting the cells around a particle's cell that can hold its neighbours.

use glam::Vec3;
use sluice_engine::Grid;
use sluice_engine::grid::REACH;

/// Calls `f(start, end)` with the sorted-index range of each row of neighbouring cells
/// (2 REACH + 1 cells along x, contiguous because keys run x fastest), for the particles whose
/// keys are `offset + cell` (0 for boundary particles, `ncells` for fluid ones).
#[inline(always)]
pub fn for_each_row(
    grid: &Grid,
    cell_begin: &[u32],
    cell: [u32; 3],
    offset: u32,
    mut f: impl FnMut(usize, usize),
) {
    let lo = |c: u32| c.saturating_sub(REACH);
    let hi = |c: u32, n: u32| (c + REACH).min(n - 1);
    let (x0, x1) = (lo(cell[0]), hi(cell[0], grid.dims[0]));
    for z in lo(cell[2])..=hi(cell[2], grid.dims[2]) {
        for y in lo(cell[1])..=hi(cell[1], grid.dims[1]) {
            let first = (offset + grid.linear([x0, y, z])) as usize;
            let last = (offset + grid.linear([x1, y, z])) as usize;
            f(cell_begin[first] as usize, cell_begin[last + 1] as usize);
        }
    }
}

/// The cell of a particle from its (sorted) key.
#[inline(always)]
pub fn cell_of(grid: &Grid, key: u32) -> [u32; 3] {
    grid.unlinear(key % grid.ncells())
}

/// The sorted particle columns the pair loops read.
pub struct Columns<'a> {
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub rho: &'a [f32],
    pub press: &'a [f32],
    pub key: &'a [u32],
}

/// Calls `hit(b, r_ab, r^2)` for every `b` in `start..end` closer to `pa` than
/// `sqrt(radius2)`, in ascending order. A NaN position is never a hit.
///
/// The test streams the position column alone, without bounds checks; only the hits
/// (about one candidate in four) touch other columns. A branch-free variant that
/// compacted hits into a buffer first measured 30% slower on the interaction.
#[inline(always)]
pub fn for_each_hit(
    pos: &[Vec3],
    start: usize,
    end: usize,
    pa: Vec3,
    radius2: f32,
    mut hit: impl FnMut(usize, Vec3, f32),
) {
    for (j, pb) in pos[start..end].iter().enumerate() {
        let dr = pa - *pb;
        let r2 = dr.length_squared();
        if r2 < radius2 {
            hit(start + j, dr, r2);
        }
    }
}
