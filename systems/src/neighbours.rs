//! Visiting the cells around a particle's cell that can hold its neighbours.

use glam::Vec3;
use sluice_engine::Grid;
use sluice_engine::grid::REACH;

/// The sorted-index ranges `(start, end)` of each row of neighbouring cells (2 REACH + 1
/// cells along x, contiguous because keys run x fastest), for the particles whose keys
/// are `offset + cell` (0 for boundary particles, `ncells` for fluid ones).
///
/// An iterator, not a callback: the pair loops then keep their sums in registers (a
/// closure capturing them by reference kept them in memory, a load and a store per pair).
#[inline(always)]
pub fn rows<'a>(grid: &'a Grid, cell_begin: &'a [u32], cell: [u32; 3], offset: u32) -> Rows<'a> {
    let lo = |c: u32| c.saturating_sub(REACH);
    let hi = |c: u32, n: u32| (c + REACH).min(n - 1);
    Rows {
        grid,
        cell_begin,
        offset,
        x: (lo(cell[0]), hi(cell[0], grid.dims[0])),
        y: (lo(cell[1]), hi(cell[1], grid.dims[1])),
        z_end: hi(cell[2], grid.dims[2]),
        next: [lo(cell[1]), lo(cell[2])],
    }
}

pub struct Rows<'a> {
    grid: &'a Grid,
    cell_begin: &'a [u32],
    offset: u32,
    x: (u32, u32),
    y: (u32, u32),
    z_end: u32,
    /// The next row's (y, z).
    next: [u32; 2],
}

impl Iterator for Rows<'_> {
    type Item = (usize, usize);

    #[inline(always)]
    fn next(&mut self) -> Option<(usize, usize)> {
        let [y, z] = self.next;
        if z > self.z_end {
            return None;
        }
        self.next = if y < self.y.1 {
            [y + 1, z]
        } else {
            [self.y.0, z + 1]
        };
        let first = (self.offset + self.grid.linear([self.x.0, y, z])) as usize;
        let last = (self.offset + self.grid.linear([self.x.1, y, z])) as usize;
        Some((
            self.cell_begin[first] as usize,
            self.cell_begin[last + 1] as usize,
        ))
    }
}

/// The cell of a particle from its (sorted) key.
#[inline(always)]
pub fn cell_of(grid: &Grid, key: u32) -> [u32; 3] {
    grid.unlinear(key % grid.ncells())
}

/// The `(b, r_ab, r^2)` of every `b` in `start..end` closer to `pa` than
/// `sqrt(radius2)`, in ascending order. A NaN position is never a hit.
///
/// The test streams the position column alone, without bounds checks; only the hits
/// (about one candidate in four) touch other columns. A branch-free variant that
/// compacted hits into a buffer first measured 30% slower on the interaction.
#[inline(always)]
pub fn hits(
    pos: &[Vec3],
    start: usize,
    end: usize,
    pa: Vec3,
    radius2: f32,
) -> impl Iterator<Item = (usize, Vec3, f32)> + '_ {
    pos[start..end]
        .iter()
        .enumerate()
        .filter_map(move |(j, pb)| {
            let dr = pa - *pb;
            let r2 = dr.length_squared();
            (r2 < radius2).then_some((start + j, dr, r2))
        })
}
