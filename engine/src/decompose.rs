//! How a distributed run cuts its domain: slabs of whole cell planes along the longest
//! axis of the particles' extent, each holding about the same number of particles.
//!
//! Cuts lie on cell planes so that a rank's cells are whole cells of the one global
//! grid: a particle's cell, and so its neighbours, are the same whatever the partition.
//! A slab is at least as wide as the halo, so that a rank's halo comes from its two
//! neighbours only.
//!
//! The cost model counts what a rank handles per step: the particles it owns and the
//! halo it receives (searched as candidates, and sent over the wire). For slabs the halo
//! per cut is fixed by the cross-section while the owned share falls as 1/N, so slabs
//! stop paying at a rank count the model names; recursive bisection in three axes, whose
//! halo shrinks with the sub-domain's surface, takes over there.

use std::ops::Range;

use glam::Vec3;

use crate::grid::Grid;
use crate::params::Params;

/// The largest rank's share over the mean, past which a run repartitions: 10% more
/// particles than the mean on one rank.
pub const DEFAULT_REBALANCE: f32 = 0.1;

/// Efficiency (owned over owned + halo) below which the model says slabs have stopped
/// paying.
pub const SLAB_EFFICIENCY_FLOOR: f64 = 0.5;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecomposeError {
    #[error(
        "{ranks} ranks do not fit: the particles span {planes} cell planes along {axis}, and each slab needs {min_planes} (the halo, {halo:.4} m, over cells of {cell:.4} m), so the most that fit is {max}"
    )]
    TooManyRanks {
        ranks: usize,
        planes: u32,
        min_planes: u32,
        axis: char,
        halo: f32,
        cell: f32,
        max: usize,
    },
    #[error("a decomposition needs at least one rank")]
    NoRanks,
    #[error("there are no particles to share out")]
    NoParticles,
}

/// One rank's part of the domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Slab {
    /// The cell planes it owns along the axis, in the global grid.
    pub planes: Range<u32>,
    /// The same planes in metres; the first and last slab reach to the domain's faces.
    pub bounds: (f32, f32),
    pub particles: usize,
    /// Particles it receives: those of its neighbours within the halo width of each of
    /// its cuts (low side, high side).
    pub halo: (usize, usize),
}

impl Slab {
    /// Owned over owned + received: the share of a rank's per-step work that the
    /// single-rank run would do too.
    pub fn efficiency(&self) -> f64 {
        let halo = self.halo.0 + self.halo.1;
        self.particles as f64 / (self.particles + halo).max(1) as f64
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Decomposition {
    /// 0, 1 or 2 for x, y, z.
    pub axis: usize,
    /// Halo width, metres: the kernel support 2h, plus the farthest ghost node's
    /// offset under mDBC (a wall particle reads the fluid around its ghost node).
    pub halo_width: f32,
    /// The particles' bounding box, for the cost model.
    pub extent: Vec3,
    pub slabs: Vec<Slab>,
}

impl Decomposition {
    pub fn axis_name(&self) -> char {
        axis_name(self.axis)
    }

    pub fn particles(&self) -> usize {
        self.slabs.iter().map(|s| s.particles).sum()
    }

    /// The largest rank's share over the mean, less 1 (0 for a perfect balance).
    pub fn imbalance(&self) -> f32 {
        imbalance(self.slabs.iter().map(|s| s.particles))
    }

    /// Particles of every slab sent to a neighbour per step.
    pub fn halo_total(&self) -> usize {
        self.slabs.iter().map(|s| s.halo.0 + s.halo.1).sum()
    }

    /// The rank that owns a particle at `x` along the axis: the first slab owns all below
    /// its upper bound and the last all above its lower one, so every particle has one.
    pub fn owner(&self, x: f32) -> usize {
        self.slabs[1..].partition_point(|s| s.bounds.0 <= x)
    }

    /// Indices of `rank`'s particles at `pos` that its neighbours need as their halo:
    /// those within the halo width of its lower cut (to rank - 1) and of its upper cut
    /// (to rank + 1). One particle can go both ways in a slab under two halos wide.
    pub fn halo_out(&self, rank: usize, pos: &[Vec3]) -> (Vec<usize>, Vec<usize>) {
        let s = &self.slabs[rank];
        let (low, high) = (rank > 0, rank + 1 < self.slabs.len());
        let w = self.halo_width;
        let mut down = Vec::new();
        let mut up = Vec::new();
        for (i, p) in pos.iter().enumerate() {
            let x = p[self.axis];
            if low && x < s.bounds.0 + w {
                down.push(i);
            }
            if high && x >= s.bounds.1 - w {
                up.push(i);
            }
        }
        (down, up)
    }

    /// Indices of the particles at `pos` that `rank` no longer owns: those now below
    /// its slab (for rank - 1) and above it (for rank + 1). A particle moves far less
    /// than a slab in a step; one that passed a whole slab is handed on from there.
    pub fn leavers(&self, rank: usize, pos: &[Vec3]) -> (Vec<usize>, Vec<usize>) {
        let mut down = Vec::new();
        let mut up = Vec::new();
        for (i, p) in pos.iter().enumerate() {
            match self.owner(p[self.axis]).cmp(&rank) {
                std::cmp::Ordering::Less => down.push(i),
                std::cmp::Ordering::Greater => up.push(i),
                std::cmp::Ordering::Equal => {}
            }
        }
        (down, up)
    }

    /// The model's speed-up over one rank: the single rank's work over the busiest
    /// rank's (owned plus halo), communication latency left out.
    pub fn speedup(&self) -> f64 {
        let busiest = self
            .slabs
            .iter()
            .map(|s| s.particles + s.halo.0 + s.halo.1)
            .max()
            .unwrap_or(1);
        self.particles() as f64 / busiest.max(1) as f64
    }
}

/// The largest of `counts` over their mean, less 1.
pub fn imbalance(counts: impl Iterator<Item = usize> + Clone) -> f32 {
    let n = counts.clone().count();
    let total: usize = counts.clone().sum();
    if n == 0 || total == 0 {
        return 0.0;
    }
    let largest = counts.max().unwrap_or(0);
    (largest as f64 * n as f64 / total as f64 - 1.0) as f32
}

/// Whether a run whose ranks now hold `counts` should repartition.
pub fn needs_rebalance(counts: impl Iterator<Item = usize> + Clone, threshold: f32) -> bool {
    imbalance(counts) > threshold
}

/// The halo a rank needs so that its own particles' rates are exactly one process's.
/// The interaction reads the halo within the kernel support 2h of the cut; mDBC's
/// `mirror` reads the fluid within 2h of each wall particle's ghost node, up to the
/// farthest ghost offset further (`ghost` is empty without mDBC). What `mirror` and the
/// Shepard filter write on the halo's outer particles, which lack neighbours here, the
/// halo's owners send again (`refresh`), so the halo need not reach their neighbours
/// too.
pub fn halo_width(params: &Params, ghost: &[Vec3]) -> f32 {
    let reach = ghost.iter().map(|g| g.length()).fold(0.0, f32::max);
    params.support() + reach
}

fn axis_name(axis: usize) -> char {
    ['x', 'y', 'z'][axis]
}

/// Cuts the particles at `pos` (the active ones: fluid and boundary) into `ranks`
/// slabs of `grid`'s cell planes along the longest axis of their extent.
pub fn slabs(
    grid: &Grid,
    pos: &[Vec3],
    ranks: usize,
    halo_width: f32,
) -> Result<Decomposition, DecomposeError> {
    if ranks == 0 {
        return Err(DecomposeError::NoRanks);
    }
    if pos.is_empty() {
        return Err(DecomposeError::NoParticles);
    }
    let (lo, hi) = pos.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let extent = hi - lo;
    let axis = (0..3)
        .filter(|&a| grid.dims[a] > 1)
        .max_by(|&a, &b| extent[a].total_cmp(&extent[b]).then(b.cmp(&a)))
        .unwrap_or(0);
    let mut count = vec![0usize; grid.dims[axis] as usize];
    for p in pos {
        count[grid.coords(*p)[axis] as usize] += 1;
    }
    let among = |from: f32, to: f32| {
        pos.iter()
            .filter(|p| p[axis] >= from && p[axis] < to)
            .count()
    };
    cut(grid, axis, &count, ranks, halo_width, extent, among)
}

impl Decomposition {
    /// Live particles at `pos` in each of `grid`'s cell planes along the axis: what
    /// `recut` takes, summed over the ranks.
    pub fn plane_counts(&self, grid: &Grid, pos: &[Vec3]) -> Vec<u64> {
        let mut count = vec![0u64; grid.dims[self.axis] as usize];
        for p in pos {
            count[grid.coords(*p)[self.axis] as usize] += 1;
        }
        count
    }

    /// The cut again, along the same axis with the same halo, for particles that now
    /// fill the planes as `count` says (`plane_counts`, over every rank). Without the
    /// positions a slab's halo is counted in whole planes: those the halo width
    /// reaches into, an upper bound.
    pub fn recut(&self, grid: &Grid, count: &[u64]) -> Result<Decomposition, DecomposeError> {
        let count: Vec<usize> = count.iter().map(|&c| c as usize).collect();
        let origin = grid.origin[self.axis];
        let in_planes = |from: f32, to: f32| -> usize {
            let a = (((from - origin) / grid.cell).floor().max(0.0) as usize).min(count.len());
            let b = (((to - origin) / grid.cell).ceil().max(0.0) as usize).min(count.len());
            count[a..b.max(a)].iter().sum()
        };
        let ranks = self.slabs.len();
        cut(
            grid,
            self.axis,
            &count,
            ranks,
            self.halo_width,
            self.extent,
            in_planes,
        )
    }
}

/// Slabs of `grid`'s cell planes along `axis` for particles that fill the planes as
/// `count` says; `among(from, to)` counts those with `from <= x < to` along it (the
/// halos).
fn cut(
    grid: &Grid,
    axis: usize,
    count: &[usize],
    ranks: usize,
    halo_width: f32,
    extent: Vec3,
    among: impl Fn(f32, f32) -> usize,
) -> Result<Decomposition, DecomposeError> {
    let planes = grid.dims[axis];
    let first = count.iter().position(|&c| c > 0).unwrap_or(0) as u32;
    let last = count.iter().rposition(|&c| c > 0).unwrap_or(0) as u32 + 1;
    let min_planes = ((halo_width / grid.cell).ceil() as u32).max(1);
    let max = ((last - first) / min_planes).max(1) as usize;
    if ranks > max {
        return Err(DecomposeError::TooManyRanks {
            ranks,
            planes: last - first,
            min_planes,
            axis: axis_name(axis),
            halo: halo_width,
            cell: grid.cell,
            max,
        });
    }
    let cuts = balanced_cuts(count, first, last, ranks, min_planes);
    let plane_at = |k: u32| grid.origin[axis] + k as f32 * grid.cell;
    let slabs = (0..ranks)
        .map(|r| {
            let planes =
                if r == 0 { 0 } else { cuts[r] }..if r + 1 == ranks { planes } else { cuts[r + 1] };
            let (a, b) = (plane_at(planes.start), plane_at(planes.end));
            let low = if r == 0 { 0 } else { among(a - halo_width, a) };
            let high = if r + 1 == ranks {
                0
            } else {
                among(b, b + halo_width)
            };
            let owned = count[planes.start as usize..planes.end as usize]
                .iter()
                .sum();
            Slab {
                bounds: (
                    if r == 0 { grid.origin[axis] } else { a },
                    if r + 1 == ranks {
                        plane_at(planes.end)
                    } else {
                        b
                    },
                ),
                planes,
                particles: owned,
                halo: (low, high),
            }
        })
        .collect();
    Ok(Decomposition {
        axis,
        halo_width,
        extent,
        slabs,
    })
}

/// The planes where slabs 1.. start: each cut at the plane whose running count comes
/// nearest `r / ranks` of the total, with every slab at least `min_planes` wide
/// within the occupied planes `first..last`.
fn balanced_cuts(
    count: &[usize],
    first: u32,
    last: u32,
    ranks: usize,
    min_planes: u32,
) -> Vec<u32> {
    let mut below = vec![0usize; count.len() + 1];
    for (k, c) in count.iter().enumerate() {
        below[k + 1] = below[k] + c;
    }
    let total = below[count.len()] as f64;
    let mut cuts = vec![first];
    for r in 1..ranks {
        let target = total * r as f64 / ranks as f64;
        let lo = cuts[r - 1] + min_planes;
        let hi = last - (ranks - r) as u32 * min_planes;
        let best = (lo..=hi)
            .min_by(|&a, &b| {
                let gap = |k: u32| (below[k as usize] as f64 - target).abs();
                gap(a).total_cmp(&gap(b))
            })
            .unwrap_or(lo);
        cuts.push(best);
    }
    cuts
}

/// The model's efficiency (owned over owned + halo) of recursive bisection in three
/// axes (two in 2D) at `ranks`, for `particles` spread evenly over a box of `extent`:
/// each part a near-cube of the box's volume over `ranks`, its halo the shell of
/// `halo_width` around it, cut off at the box's faces.
pub fn bisection_efficiency(extent: Vec3, dim: u32, ranks: usize, halo_width: f32) -> f64 {
    let axes = if dim == 2 { 2 } else { 3 };
    let sides = [extent.x as f64, extent.y as f64, extent.z as f64];
    let mut parts = [1usize; 3];
    let mut n = ranks;
    while n > 1 {
        let a = (0..axes)
            .max_by(|&a, &b| (sides[a] / parts[a] as f64).total_cmp(&(sides[b] / parts[b] as f64)))
            .unwrap_or(0);
        let factor = smallest_factor(n);
        parts[a] *= factor;
        n /= factor;
    }
    let w = halo_width as f64;
    let (mut owned, mut with_halo) = (1.0, 1.0);
    for a in 0..axes {
        let side = sides[a] / parts[a] as f64;
        let grown = if parts[a] == 1 { side } else { side + 2.0 * w };
        owned *= side;
        with_halo *= grown;
    }
    owned / with_halo
}

fn smallest_factor(n: usize) -> usize {
    (2..=n).find(|f| n.is_multiple_of(*f)).unwrap_or(n)
}

/// Slab efficiency at `ranks` for particles spread evenly along `length`: a slab of
/// `length / ranks` receives `halo_width` from each inner side.
pub fn slab_efficiency(length: f32, ranks: usize, halo_width: f32) -> f64 {
    if ranks <= 1 {
        return 1.0;
    }
    let slab = length as f64 / ranks as f64;
    slab / (slab + 2.0 * halo_width as f64)
}

/// The rank count past which slabs fall below [`SLAB_EFFICIENCY_FLOOR`]: where a slab's
/// halo equals what it owns.
pub fn slab_limit(length: f32, halo_width: f32) -> usize {
    let floor = SLAB_EFFICIENCY_FLOOR;
    ((length as f64 * (1.0 - floor) / (2.0 * halo_width as f64 * floor)).floor() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(max: Vec3, cell: f32) -> Grid {
        Grid::new(Vec3::ZERO, max, 2.0 * cell, 3)
    }

    /// A lattice of spacing `dp` filling `[0, len)` in x, `[0, 1)` in y and z.
    fn lattice(len: f32, dp: f32) -> Vec<Vec3> {
        let n = |l: f32| (l / dp).round() as usize;
        let mut out = Vec::new();
        for i in 0..n(len) {
            for j in 0..n(1.0) {
                for k in 0..n(1.0) {
                    out.push(Vec3::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5) * dp);
                }
            }
        }
        out
    }

    #[test]
    fn an_even_block_splits_into_equal_slabs_along_its_longest_axis() {
        let g = grid(Vec3::new(4.0, 1.0, 1.0), 0.1);
        let pos = lattice(4.0, 0.05);
        let d = slabs(&g, &pos, 4, 0.2).unwrap();
        assert_eq!(d.axis, 0);
        assert_eq!(d.particles(), pos.len());
        for s in &d.slabs {
            assert_eq!(s.particles, pos.len() / 4, "{s:?}");
            assert_eq!(s.planes.len(), 10);
        }
        assert!(d.imbalance().abs() < 1e-6);
        // 0.2 m of a 1 m x 1 m section at 20 x 20 particles per 0.05 m plane: 4 planes.
        assert_eq!(d.slabs[0].halo, (0, 4 * 400));
        assert_eq!(d.slabs[1].halo, (1600, 1600));
        assert_eq!(d.slabs[3].halo, (1600, 0));
        // Slab 1: 8,000 owned over 11,200 handled.
        assert!((d.slabs[1].efficiency() - 8000.0 / 11200.0).abs() < 1e-12);
        assert!((d.speedup() - 32000.0 / 11200.0).abs() < 1e-9);
    }

    #[test]
    fn cuts_follow_the_particles_not_the_box() {
        // Particles only in the first quarter of a long box: every cut falls inside it.
        let g = grid(Vec3::new(4.0, 1.0, 1.0), 0.1);
        let pos = lattice(1.0, 0.05);
        let d = slabs(&g, &pos, 2, 0.2).unwrap();
        assert_eq!(d.slabs[1].planes.start, 5);
        assert_eq!(d.slabs[0].particles, d.slabs[1].particles);
        assert_eq!(d.slabs[1].planes.end, g.dims[0]);
        assert_eq!(d.slabs[1].bounds.1, g.dims[0] as f32 * g.cell);
    }

    #[test]
    fn an_uneven_load_is_balanced_on_cell_planes() {
        // Twice as dense in the first half: the cut moves left of the middle.
        let g = grid(Vec3::new(4.0, 1.0, 1.0), 0.1);
        let mut pos = lattice(4.0, 0.1);
        pos.extend(lattice(2.0, 0.1).iter().map(|p| *p + Vec3::splat(0.01)));
        let d = slabs(&g, &pos, 2, 0.2).unwrap();
        assert!(d.slabs[0].planes.end < 20, "{:?}", d.slabs);
        assert!(d.imbalance() < 0.05, "{}", d.imbalance());
        assert!(!needs_rebalance(
            d.slabs.iter().map(|s| s.particles),
            DEFAULT_REBALANCE
        ));
        assert!(needs_rebalance(
            [80usize, 120].into_iter(),
            DEFAULT_REBALANCE
        ));
    }

    /// The water has run to the far end: cut again from the plane counts, the slabs
    /// follow it and hold the cut `slabs` would make from the positions themselves.
    #[test]
    fn a_recut_from_plane_counts_follows_the_particles() {
        let g = grid(Vec3::new(4.0, 1.0, 1.0), 0.1);
        let before = lattice(4.0, 0.1);
        let d = slabs(&g, &before, 3, 0.2).unwrap();
        let mut after = lattice(4.0, 0.1);
        after.extend(
            lattice(1.0, 0.1)
                .iter()
                .map(|p| *p + Vec3::new(3.0, 0.01, 0.01)),
        );
        let counts: Vec<u64> = d.plane_counts(&g, &after);
        let held = (0..3).map(|r| after.iter().filter(|p| d.owner(p.x) == r).count());
        assert!(needs_rebalance(held, DEFAULT_REBALANCE));
        let again = d.recut(&g, &counts).unwrap();
        let fresh = slabs(&g, &after, 3, 0.2).unwrap();
        assert_eq!(again.axis, d.axis);
        assert_eq!(again.halo_width, d.halo_width);
        let planes =
            |d: &Decomposition| d.slabs.iter().map(|s| s.planes.clone()).collect::<Vec<_>>();
        assert_eq!(planes(&again), planes(&fresh));
        assert!(again.imbalance() < 0.05, "{:?}", again.slabs);
        // Halos in whole planes: at least the particles within the halo width.
        for (a, f) in again.slabs.iter().zip(&fresh.slabs) {
            assert_eq!(a.particles, f.particles);
            assert!(a.halo.0 >= f.halo.0 && a.halo.1 >= f.halo.1, "{a:?} {f:?}");
        }
    }

    #[test]
    fn more_ranks_than_slabs_of_the_halo_width_are_refused() {
        let g = grid(Vec3::new(1.0, 1.0, 1.0), 0.1);
        let pos = lattice(1.0, 0.05);
        let err = slabs(&g, &pos, 6, 0.2).unwrap_err();
        assert_eq!(
            err,
            DecomposeError::TooManyRanks {
                ranks: 6,
                planes: 10,
                min_planes: 2,
                axis: 'x',
                halo: 0.2,
                cell: 0.1,
                max: 5,
            }
        );
        assert!(err.to_string().contains("the most that fit is 5"));
        assert!(slabs(&g, &pos, 5, 0.2).is_ok());
        assert_eq!(slabs(&g, &pos, 0, 0.2), Err(DecomposeError::NoRanks));
        assert_eq!(slabs(&g, &[], 1, 0.2), Err(DecomposeError::NoParticles));
    }

    /// Every particle has one owner, the slab whose planes hold it; each rank's owned
    /// particles plus the halos its neighbours send hold every particle within the halo
    /// width of its slab, and no more than a halo width beyond it.
    #[test]
    fn owners_halos_and_leavers_follow_the_slabs() {
        let g = grid(Vec3::new(4.0, 1.0, 1.0), 0.1);
        let pos = lattice(4.0, 0.05);
        let d = slabs(&g, &pos, 4, 0.2).unwrap();
        let owner: Vec<usize> = pos.iter().map(|p| d.owner(p.x)).collect();
        for (r, s) in d.slabs.iter().enumerate() {
            assert_eq!(owner.iter().filter(|&&o| o == r).count(), s.particles);
        }
        assert_eq!(d.owner(-5.0), 0);
        assert_eq!(d.owner(50.0), 3);
        let mine = |r: usize| -> Vec<usize> { (0..pos.len()).filter(|&i| owner[i] == r).collect() };
        let sent: Vec<(Vec<usize>, Vec<usize>)> = (0..4)
            .map(|r| {
                let own = mine(r);
                let own_pos: Vec<Vec3> = own.iter().map(|&i| pos[i]).collect();
                let (down, up) = d.halo_out(r, &own_pos);
                (
                    down.iter().map(|&k| own[k]).collect(),
                    up.iter().map(|&k| own[k]).collect(),
                )
            })
            .collect();
        for (r, s) in d.slabs.iter().enumerate() {
            let mut held: Vec<usize> = mine(r);
            if r > 0 {
                held.extend(&sent[r - 1].1);
            }
            if r < 3 {
                held.extend(&sent[r + 1].0);
            }
            let (lo, hi) = (s.bounds.0 - 0.2, s.bounds.1 + 0.2);
            for (i, p) in pos.iter().enumerate() {
                let near = p.x >= lo && p.x < hi;
                assert_eq!(held.contains(&i), near, "rank {r}, particle at {}", p.x);
            }
            assert_eq!(held.len(), s.particles + s.halo.0 + s.halo.1);
        }
        // Two particles pushed past rank 1's cuts leave it, one each way.
        let moved = [
            Vec3::new(d.slabs[1].bounds.0 - 0.01, 0.5, 0.5),
            Vec3::new(d.slabs[1].bounds.1 + 0.01, 0.5, 0.5),
            Vec3::new(d.slabs[1].bounds.0 + 0.01, 0.5, 0.5),
        ];
        assert_eq!(d.leavers(1, &moved), (vec![0], vec![1]));
    }

    #[test]
    fn the_model_hands_over_from_slabs_to_bisection() {
        // The 8M-particle case: about 420 cells of h along 3.22 m, 2h = 2 cells.
        let (len, halo) = (3.22, 2.0 * 3.22 / 420.0);
        let limit = slab_limit(len, halo);
        assert!(
            (slab_efficiency(len, limit, halo) - SLAB_EFFICIENCY_FLOOR).abs() < 0.01,
            "{limit}"
        );
        assert!(slab_efficiency(len, limit + 1, halo) < SLAB_EFFICIENCY_FLOOR);
        assert!((104..=105).contains(&limit), "{limit}");
        let extent = Vec3::new(3.22, 1.0, 1.0);
        let (slabs, bisection) = (
            slab_efficiency(len, 512, halo),
            bisection_efficiency(extent, 3, 512, halo),
        );
        assert!((slabs - 0.17).abs() < 0.01, "{slabs}");
        assert!((bisection - 0.62).abs() < 0.01, "{bisection}");
        assert!((bisection_efficiency(extent, 3, 1, halo) - 1.0).abs() < 1e-12);
        // Two ranks of a long box: bisection cuts x once, as a slab does.
        let two = bisection_efficiency(extent, 3, 2, halo);
        assert!((two - slab_efficiency(len, 2, halo)).abs() < 1e-9, "{two}");
    }
}
