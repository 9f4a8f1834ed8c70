//! A cell's neighbourhood packed end to end, so that the search over it runs in whole
//! vectors.
//!
//! Every particle of a cell has the same candidates: the rows of cells around it. Read
//! in place, those are 25 rows (9 in 2D) of about 25 candidates each, so one or two
//! vectors a row with the last one part empty, and the row's set-up around each. Packed
//! once per cell into contiguous x/y/z/index columns, the particles of the cell (about
//! five at h = sqrt(3) dp) each test them in whole vectors from memory a few kilobytes
//! long, which stays in L1. The hits come out as the rows gave them, in the same order,
//! so a loop's pairs and sums are the same as from the rows read in place.

use glam::Vec3;

use sluice_engine::Grid;

use crate::lanes::{Wide, load_f32s, load_u32s};
use crate::neighbours::{cell_of, rows};

/// The widest vector a search loads (AVX-512's 16 f32): the columns are padded by it.
const PAD: usize = 16;

/// The candidates of the cell last packed, with their sorted indices.
#[derive(Default)]
pub struct Packed {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    index: Vec<u32>,
    /// The key of the cell packed; `None` before the first.
    key: Option<u32>,
    /// Packed position minus sorted index along the row that holds the cell's own
    /// particles, if one does (the fluid rows of a boundary particle or a ghost node
    /// do not).
    own_shift: Option<isize>,
}

impl Packed {
    /// Packs the candidates `rows` yields from `pos` for the cell `key` (`a` one of its
    /// particles, `usize::MAX` for a point that is none), unless that cell is packed
    /// already. Returns the packed position of `a`, or `usize::MAX` where it is not a
    /// candidate.
    #[inline(always)]
    pub fn around<R: Iterator<Item = (usize, usize)>>(
        &mut self,
        key: u32,
        a: usize,
        pos: &[Vec3],
        rows: impl FnOnce() -> R,
    ) -> usize {
        if self.key != Some(key) {
            self.key = Some(key);
            self.own_shift = None;
            let Packed { x, y, z, index, .. } = self;
            x.clear();
            y.clear();
            z.clear();
            index.clear();
            for (start, end) in rows() {
                if (start..end).contains(&a) {
                    self.own_shift = Some(index.len() as isize - start as isize);
                }
                let row = &pos[start..end];
                x.extend(row.iter().map(|p| p.x));
                y.extend(row.iter().map(|p| p.y));
                z.extend(row.iter().map(|p| p.z));
                index.extend(start as u32..end as u32);
            }
            for column in [&mut *x, &mut *y, &mut *z] {
                column.extend([f32::NAN; PAD]);
            }
            index.extend([0; PAD]);
        }
        self.own_shift
            .map_or(usize::MAX, |shift| (a as isize + shift) as usize)
    }

    /// How many candidates are packed.
    #[inline(always)]
    fn len(&self) -> usize {
        self.index.len().saturating_sub(PAD)
    }
}

/// The sorted indices of the packed candidates closer to `pa` than `sqrt(radius2)`, the
/// one at packed position `own` left out (`usize::MAX`: none), in packed order, into
/// `hits[..n]`; returns n. A vector of candidates is tested at once and its hits are
/// packed without a branch; a NaN position is never a hit.
#[inline(always)]
pub fn search<S: Wide>(
    s: S,
    packed: &Packed,
    pa: Vec3,
    own: usize,
    radius2: f32,
    hits: &mut Vec<u32>,
) -> usize {
    let w = S::F32_LANES;
    let len = packed.len();
    if hits.len() < len + w {
        hits.resize(len + w, 0);
    }
    let reach = s.splat_f32s(radius2);
    let (ax, ay, az) = (s.splat_f32s(pa.x), s.splat_f32s(pa.y), s.splat_f32s(pa.z));
    let mut n = 0;
    let mut j = 0;
    while j < len {
        let dx = s.sub_f32s(ax, load_f32s::<S>(&packed.x[j..]));
        let dy = s.sub_f32s(ay, load_f32s::<S>(&packed.y[j..]));
        let dz = s.sub_f32s(az, load_f32s::<S>(&packed.z[j..]));
        let r2 = s.add_f32s(
            s.add_f32s(s.mul_f32s(dx, dx), s.mul_f32s(dy, dy)),
            s.mul_f32s(dz, dz),
        );
        let mut bits = s.bits(s.less_than_f32s(r2, reach));
        if len - j < w {
            bits &= (1 << (len - j)) - 1;
        }
        let skip = own.wrapping_sub(j);
        if skip < w {
            bits &= !(1 << skip);
        }
        n += s.compress(bits, load_u32s::<S>(&packed.index[j..]), &mut hits[n..]);
        j += w;
    }
    n
}

/// What a search loop keeps from one particle to the next: the neighbourhood last
/// packed and the hit list.
#[derive(Default)]
pub struct Scratch {
    pub packed: Packed,
    pub hits: Vec<u32>,
}

impl Scratch {
    /// The neighbours of particle `a` of `pos` (`key` its sort key) closer than
    /// `sqrt(radius2)`: among the boundary particles, then the fluid ones (`interact`),
    /// or among the fluid ones alone (`confine`, `filter`); into `hits[..n]`, padded to
    /// a whole vector with `a` itself. Returns n.
    #[inline(always)]
    pub fn neighbours<S: Wide>(
        &mut self,
        s: S,
        (grid, cell_begin): (&Grid, &[u32]),
        (pos, key): (&[Vec3], u32),
        (a, radius2): (usize, f32),
        with_boundary: bool,
    ) -> usize {
        let cell = cell_of(grid, key);
        let own = self.packed.around(key, a, pos, || {
            let boundary = with_boundary.then(|| rows(grid, cell_begin, cell, 0));
            boundary
                .into_iter()
                .flatten()
                .chain(rows(grid, cell_begin, cell, grid.ncells()))
        });
        let n = search(s, &self.packed, pos[a], own, radius2, &mut self.hits);
        let whole = n.div_ceil(S::F32_LANES) * S::F32_LANES;
        self.hits[n..whole].fill(a as u32);
        n
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;
    use sluice_engine::{Grid, Kind, Lanes};

    use super::Scratch;
    use crate::lanes::{Wide, Widths, by_width};
    use crate::neighbours::{cell_of, hits, rows};

    /// A sorted cloud: boundary particles on the floor, fluid above, one fluid particle
    /// at NaN; with its keys and the start of each key's run.
    struct Cloud {
        grid: Grid,
        pos: Vec<Vec3>,
        key: Vec<u32>,
        cell_begin: Vec<u32>,
    }

    fn cloud() -> Cloud {
        let grid = Grid::new(Vec3::ZERO, Vec3::ONE, 0.2, 3);
        let mut seed = 12345u32;
        let mut unit = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1 << 24) as f32
        };
        let mut kinds = Vec::new();
        for k in 0..4000 {
            let (x, y) = (unit(), unit());
            if k < 600 {
                kinds.push((Kind::BOUNDARY, Vec3::new(x, y, 0.02 * unit())));
            } else {
                kinds.push((Kind::FLUID, Vec3::new(x, y, unit())));
            }
        }
        kinds.push((Kind::FLUID, Vec3::NAN));
        let mut keyed: Vec<(u32, Vec3)> = kinds
            .iter()
            .map(|&(kind, p)| (grid.key(kind, p), p))
            .collect();
        keyed.sort_by_key(|&(key, _)| key);
        let key: Vec<u32> = keyed.iter().map(|k| k.0).collect();
        let cell_begin = (0..=grid.nkeys())
            .map(|k| key.partition_point(|&x| x < k) as u32)
            .collect();
        let pos = keyed.iter().map(|k| k.1).collect();
        Cloud {
            grid,
            pos,
            key,
            cell_begin,
        }
    }

    /// Every particle's hits, `interact`'s way for fluid particles (boundary rows, then
    /// fluid rows) and `confine`'s for boundary ones (fluid rows).
    struct AllHits<'a>(&'a Cloud);

    impl AllHits<'_> {
        fn rows(&self, a: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
            let Cloud {
                grid,
                key,
                cell_begin,
                ..
            } = self.0;
            let cell = cell_of(grid, key[a]);
            let fluid = key[a] >= grid.ncells();
            let boundary = rows(grid, cell_begin, cell, 0).filter(move |_| fluid);
            boundary.chain(rows(grid, cell_begin, cell, grid.ncells()))
        }
    }

    const REACH2: f32 = 0.04;

    impl Widths for AllHits<'_> {
        type Output = Vec<Vec<u32>>;

        fn scalar(self) -> Vec<Vec<u32>> {
            let pos = &self.0.pos;
            (0..pos.len())
                .map(|a| {
                    self.rows(a)
                        .flat_map(|(start, end)| hits(pos, start, end, pos[a], REACH2))
                        .filter(|&(b, ..)| b != a)
                        .map(|(b, ..)| b as u32)
                        .collect()
                })
                .collect()
        }

        fn wide<S: Wide>(self, s: S) -> Vec<Vec<u32>> {
            let Cloud {
                grid,
                pos,
                key,
                cell_begin,
            } = self.0;
            let mut scratch = Scratch::default();
            (0..pos.len())
                .map(|a| {
                    let fluid = key[a] >= grid.ncells();
                    let cells = (grid, &cell_begin[..]);
                    let n = scratch.neighbours(s, cells, (pos, key[a]), (a, REACH2), fluid);
                    scratch.hits[..n].to_vec()
                })
                .collect()
        }
    }

    /// Packed once per cell and searched in whole vectors, a neighbourhood gives every
    /// particle of the cell the hits that reading its rows in place gives, in the same
    /// order, itself left out and the NaN particle never a hit: so the pair loops sum
    /// the same pairs in the same order as before the packing.
    #[test]
    fn a_packed_neighbourhood_gives_the_rows_hits_in_their_order() {
        let cloud = cloud();
        let want = by_width(Lanes::Scalar, AllHits(&cloud));
        let pairs: usize = want.iter().map(Vec::len).sum();
        assert!(pairs > 40 * cloud.pos.len(), "{pairs} pairs");
        let nan = cloud.pos.iter().position(|p| p.is_nan()).unwrap() as u32;
        assert!(want.iter().all(|h| !h.contains(&nan)));
        for lanes in Lanes::on_this_cpu() {
            if lanes == Lanes::Scalar {
                continue;
            }
            let got = by_width(lanes, AllHits(&cloud));
            for (a, (got, want)) in got.iter().zip(&want).enumerate() {
                assert_eq!(got, want, "{lanes}: particle {a}");
            }
        }
    }
}
