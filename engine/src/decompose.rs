//! How a distributed run cuts its domain: slabs of whole cell planes along the longest
//! axis of the particles' extent, each holding about the same number of particles.
//!
//! Cuts lie on cell planes so that a rank's cells are whole cells of the one global
//! grid: a particle's cell, and so its neighbours, are the same whatever the partition.
//! A slab is at least as wide as the halo, so that a rank's halo comes from its two
//! neighbours only.
//!
//! Slabs balance work, not particle counts: a wall particle's pair loop (`confine` or
//! `mirror`, over its fluid neighbours) costs a fraction of a fluid particle's
//! (`interact`, over all of them), and a slab of empty tank is mostly walls
//! ([`wall_cost`]). The cost model counts what a rank handles per step: the work of the
//! particles it owns and the halo it receives (searched as candidates, and sent over the
//! wire). For slabs the halo
//! per cut is fixed by the cross-section while the owned share falls as 1/N, so slabs
//! stop paying at a rank count the model names; recursive bisection in three axes, whose
//! halo shrinks with the sub-domain's surface, takes over there.

use std::ops::Range;

use glam::Vec3;

use crate::grid::Grid;
use crate::params::Params;
use crate::particles::Kind;

/// The largest rank's load over the mean, past which a run repartitions: 10% more
/// than the mean on one rank.
pub const DEFAULT_REBALANCE: f32 = 0.1;

/// What a halo particle costs the rank that receives it, over an owned fluid particle's
/// work: it is packed, sent, appended, binned and sorted, but never interacted (its
/// owner computes its rates). Measured on `spheric_test2` at dp 0.02, 2 ranks of one
/// thread: the rank of water spent 2.1 ms a step in `exchange`, `migrate` and `refresh`
/// for about 5,000 halo particles each way, and 1.9% of its step in the NL systems,
/// against about 2 µs of work for each fluid particle it owns.
pub const HALO_COST: f64 = 0.2;

/// A fluid particle's load, the unit of [`Decomposition::load`]: loads are integers so
/// that every rank sums them to the same cut.
pub const FLUID_LOAD: u64 = 1000;

/// A wall particle's work per step over a fluid particle's, for a pipeline with
/// `sweeps` interaction sweeps a step (2 with Symplectic) and mDBC (`modified`) or not.
///
/// A fluid particle's sweep (`interact`) visits all its neighbours; a dynamic wall
/// particle's (`confine`, one per sweep) only its fluid ones, with fewer terms, and
/// costs 0.17 of it; mDBC's `mirror` interpolates the fluid around each wall particle's
/// ghost node once a step, 0.23 of a fluid sweep. Measured on `spheric_test2` at dp 0.02,
/// one rank of one thread, AVX2 (`sluice run ... --threads 1 --steps 40`): `confine`
/// 5.3% of the step over 29,908 walls against `interact` and `filter` 92.2% over 80,703
/// fluid particles; with mDBC (`spheric_test2_modern`, 93,144 walls, Symplectic)
/// `mirror` 11.4% against `interact`'s 87.0% over two sweeps. Balanced by count, the
/// rank of empty tank waited 26-28% (2011 scheme) and 59-62% (modern) of its step for the
/// rank of water.
pub fn wall_cost(modified: bool, sweeps: u32) -> f32 {
    if modified {
        0.23 / sweeps.max(1) as f32
    } else {
        0.17
    }
}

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
    /// The work of the particles it owns, in [`FLUID_LOAD`]s: what the cuts balance.
    pub load: u64,
}

impl Slab {
    /// The work of its owned particles over that plus its halo's ([`HALO_COST`]): the
    /// share of a rank's per-step work that the single-rank run would do too.
    pub fn efficiency(&self) -> f64 {
        self.load as f64 / self.work().max(f64::MIN_POSITIVE)
    }

    /// The model's work of a step on this slab, in [`FLUID_LOAD`]s: owned and halo.
    fn work(&self) -> f64 {
        let halo = (self.halo.0 + self.halo.1) as f64;
        self.load as f64 + HALO_COST * FLUID_LOAD as f64 * halo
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
    /// A wall particle's load over a fluid particle's ([`wall_cost`]).
    pub wall_cost: f32,
    pub slabs: Vec<Slab>,
}

impl Decomposition {
    pub fn axis_name(&self) -> char {
        axis_name(self.axis)
    }

    pub fn particles(&self) -> usize {
        self.slabs.iter().map(|s| s.particles).sum()
    }

    /// The largest rank's load over the mean, less 1 (0 for a perfect balance).
    pub fn imbalance(&self) -> f32 {
        imbalance(self.slabs.iter().map(|s| s.load))
    }

    /// What a particle of `kind` adds to its rank's load (nothing, excluded).
    pub fn load(&self, kind: Kind) -> u64 {
        load(kind, self.wall_cost)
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
        let busiest = self.slabs.iter().map(Slab::work).fold(0.0, f64::max);
        let total: u64 = self.slabs.iter().map(|s| s.load).sum();
        total as f64 / busiest.max(f64::MIN_POSITIVE)
    }
}

/// What a particle of `kind` costs, in [`FLUID_LOAD`]s, where a wall particle costs
/// `wall_cost` of a fluid one.
pub fn load(kind: Kind, wall_cost: f32) -> u64 {
    match kind {
        Kind::FLUID => FLUID_LOAD,
        Kind::BOUNDARY => (wall_cost as f64 * FLUID_LOAD as f64).round() as u64,
        _ => 0,
    }
}

/// The largest of `loads` over their mean, less 1.
pub fn imbalance(loads: impl Iterator<Item = u64> + Clone) -> f32 {
    let n = loads.clone().count();
    let total: u64 = loads.clone().sum();
    if n == 0 || total == 0 {
        return 0.0;
    }
    let largest = loads.max().unwrap_or(0);
    (largest as f64 * n as f64 / total as f64 - 1.0) as f32
}

/// Whether a run whose ranks now carry `loads` should repartition.
pub fn needs_rebalance(loads: impl Iterator<Item = u64> + Clone, threshold: f32) -> bool {
    imbalance(loads) > threshold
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

/// Cuts the particles at `pos` (the active ones: fluid and boundary, of `kind`) into
/// `ranks` slabs of `grid`'s cell planes along the longest axis of their extent, each
/// with about the same load, a wall particle costing `wall_cost` of a fluid one.
pub fn slabs(
    grid: &Grid,
    (pos, kind): (&[Vec3], &[Kind]),
    wall_cost: f32,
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
    let planes = Planes::of(grid, axis, (pos, kind), wall_cost);
    let among = |from: f32, to: f32| {
        pos.iter()
            .filter(|p| p[axis] >= from && p[axis] < to)
            .count()
    };
    let shape = Shape {
        axis,
        halo_width,
        extent,
        wall_cost,
    };
    cut(grid, shape, &planes, ranks, among)
}

/// Particles and their load in each cell plane along a cut's axis: what a cut is made
/// from, and what `rebalance` sums over the ranks.
#[derive(Clone, Debug, PartialEq)]
pub struct Planes {
    pub count: Vec<u64>,
    pub load: Vec<u64>,
}

impl Planes {
    fn of(grid: &Grid, axis: usize, (pos, kind): (&[Vec3], &[Kind]), wall_cost: f32) -> Planes {
        let n = grid.dims[axis] as usize;
        let mut planes = Planes {
            count: vec![0; n],
            load: vec![0; n],
        };
        for (p, &k) in pos.iter().zip(kind) {
            let plane = grid.coords(*p)[axis] as usize;
            planes.count[plane] += 1;
            planes.load[plane] += load(k, wall_cost);
        }
        planes
    }

    /// Both columns end to end, for one reduction over the ranks.
    pub fn to_words(&self) -> Vec<u64> {
        [self.count.as_slice(), self.load.as_slice()].concat()
    }

    pub fn from_words(words: &[u64]) -> Planes {
        let (count, load) = words.split_at(words.len() / 2);
        Planes {
            count: count.to_vec(),
            load: load.to_vec(),
        }
    }
}

/// What a cut keeps from the one before it.
struct Shape {
    axis: usize,
    halo_width: f32,
    extent: Vec3,
    wall_cost: f32,
}

impl Decomposition {
    /// Live particles at `pos`, of `kind`, in each of `grid`'s cell planes along the
    /// axis: what `recut` takes, summed over the ranks.
    pub fn planes(&self, grid: &Grid, particles: (&[Vec3], &[Kind])) -> Planes {
        Planes::of(grid, self.axis, particles, self.wall_cost)
    }

    /// The cut again, along the same axis with the same halo, for particles that now
    /// fill the planes as `planes` says (`Decomposition::planes`, over every rank).
    /// Without the positions a slab's halo is counted in whole planes: those the halo
    /// width reaches into, an upper bound.
    pub fn recut(&self, grid: &Grid, planes: &Planes) -> Result<Decomposition, DecomposeError> {
        let count = &planes.count;
        let origin = grid.origin[self.axis];
        let in_planes = |from: f32, to: f32| -> usize {
            let a = (((from - origin) / grid.cell).floor().max(0.0) as usize).min(count.len());
            let b = (((to - origin) / grid.cell).ceil().max(0.0) as usize).min(count.len());
            count[a..b.max(a)].iter().sum::<u64>() as usize
        };
        let shape = Shape {
            axis: self.axis,
            halo_width: self.halo_width,
            extent: self.extent,
            wall_cost: self.wall_cost,
        };
        cut(grid, shape, planes, self.slabs.len(), in_planes)
    }
}

/// Slabs of `grid`'s cell planes along the shape's axis for particles that fill the
/// planes as `planes` says; `among(from, to)` counts those with `from <= x < to` along
/// it (the halos).
fn cut(
    grid: &Grid,
    shape: Shape,
    planes_of: &Planes,
    ranks: usize,
    among: impl Fn(f32, f32) -> usize,
) -> Result<Decomposition, DecomposeError> {
    let Shape {
        axis,
        halo_width,
        extent,
        wall_cost,
    } = shape;
    let count = &planes_of.count;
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
    let cuts = balanced_cuts(&planes_of.load, first, last, ranks, min_planes);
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
            let range = planes.start as usize..planes.end as usize;
            let owned = count[range.clone()].iter().sum::<u64>() as usize;
            Slab {
                load: planes_of.load[range].iter().sum(),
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
        wall_cost,
        slabs,
    })
}

/// The planes where slabs 1.. start: each cut at the plane whose running load comes
/// nearest `r / ranks` of the total, with every slab at least `min_planes` wide
/// within the occupied planes `first..last`.
fn balanced_cuts(load: &[u64], first: u32, last: u32, ranks: usize, min_planes: u32) -> Vec<u32> {
    let mut below = vec![0u64; load.len() + 1];
    for (k, c) in load.iter().enumerate() {
        below[k + 1] = below[k] + c;
    }
    let total = below[load.len()] as f64;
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

/// The model's efficiency (owned over owned + halo, the halo at [`HALO_COST`]) of
/// recursive bisection in three axes (two in 2D) at `ranks`, for particles spread
/// evenly over a box of `extent`: each part a near-cube of the box's volume over
/// `ranks`, its halo the shell of `halo_width` around it, cut off at the box's faces.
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
    owned / (owned + HALO_COST * (with_halo - owned))
}

fn smallest_factor(n: usize) -> usize {
    (2..=n).find(|f| n.is_multiple_of(*f)).unwrap_or(n)
}

/// Slab efficiency at `ranks` for particles spread evenly along `length`: a slab of
/// `length / ranks` receives `halo_width` from each inner side, at [`HALO_COST`].
pub fn slab_efficiency(length: f32, ranks: usize, halo_width: f32) -> f64 {
    if ranks <= 1 {
        return 1.0;
    }
    let slab = length as f64 / ranks as f64;
    slab / (slab + 2.0 * HALO_COST * halo_width as f64)
}

/// How many slabs `length` takes: as many as fit, each at least a halo wide. Their
/// efficiency is not what stops them: with the halo at [`HALO_COST`] a slab one halo
/// wide still does 1 / (1 + 2 HALO_COST) = 71% of its work for its own particles.
pub fn slab_limit(length: f32, halo_width: f32) -> usize {
    ((length as f64 / halo_width as f64 + 1e-6).floor() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(max: Vec3, cell: f32) -> Grid {
        Grid::new(Vec3::ZERO, max, 2.0 * cell, 3)
    }

    /// Slabs of fluid particles only, with a 0.2 m halo.
    fn fluid_slabs(g: &Grid, pos: &[Vec3], ranks: usize) -> Result<Decomposition, DecomposeError> {
        slabs(g, (pos, &vec![Kind::FLUID; pos.len()]), 0.2, ranks, 0.2)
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
        let d = fluid_slabs(&g, &pos, 4).unwrap();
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
        // Slab 1: 8,000 owned, and 3,200 halo particles at a fifth of the work each.
        let work = 8000.0 + HALO_COST * 3200.0;
        assert!((d.slabs[1].efficiency() - 8000.0 / work).abs() < 1e-12);
        assert!((d.speedup() - 32000.0 / work).abs() < 1e-9);
    }

    #[test]
    fn cuts_follow_the_particles_not_the_box() {
        // Particles only in the first quarter of a long box: every cut falls inside it.
        let g = grid(Vec3::new(4.0, 1.0, 1.0), 0.1);
        let pos = lattice(1.0, 0.05);
        let d = fluid_slabs(&g, &pos, 2).unwrap();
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
        let d = fluid_slabs(&g, &pos, 2).unwrap();
        assert!(d.slabs[0].planes.end < 20, "{:?}", d.slabs);
        assert!(d.imbalance() < 0.05, "{}", d.imbalance());
        assert!(!needs_rebalance(
            d.slabs.iter().map(|s| s.load),
            DEFAULT_REBALANCE
        ));
        assert!(needs_rebalance([80u64, 120].into_iter(), DEFAULT_REBALANCE));
    }

    /// Water in one half of a tank, walls along all of it: balanced by work, the slab
    /// of empty tank takes more particles (mostly walls) and the loads come out even,
    /// where a cut by count would give the water's slab the heavier share.
    #[test]
    fn walls_weigh_less_than_water() {
        let g = grid(Vec3::new(4.0, 1.0, 1.0), 0.1);
        let water = lattice(2.0, 0.05)
            .into_iter()
            .filter(|p| p.z >= 0.1)
            .map(|p| p + Vec3::X * 2.0);
        let floor = lattice(4.0, 0.05).into_iter().filter(|p| p.z < 0.1);
        let pos: Vec<Vec3> = floor.chain(water).collect();
        let kind: Vec<Kind> = pos
            .iter()
            .map(|p| {
                if p.z < 0.1 {
                    Kind::BOUNDARY
                } else {
                    Kind::FLUID
                }
            })
            .collect();
        let (walls, cost) = (2 * 80 * 20, wall_cost(false, 1));
        assert_eq!(kind.iter().filter(|&&k| k == Kind::BOUNDARY).count(), walls);
        let by_work = slabs(&g, (&pos, &kind), cost, 2, 0.2).unwrap();
        let by_count = slabs(&g, (&pos, &kind), 1.0, 2, 0.2).unwrap();
        assert!(by_work.imbalance() < 0.02, "{:?}", by_work.slabs);
        assert!(
            by_work.slabs[0].particles > by_count.slabs[0].particles,
            "{:?} {:?}",
            by_work.slabs,
            by_count.slabs
        );
        // The count-balanced cut, weighed by work: the water's slab carries more.
        let work = |d: &Decomposition, r: usize| -> u64 {
            pos.iter()
                .zip(&kind)
                .filter(|(p, _)| d.owner(p.x) == r)
                .map(|(_, &k)| load(k, cost))
                .sum()
        };
        let unbalanced = imbalance([work(&by_count, 0), work(&by_count, 1)].into_iter());
        assert!(unbalanced > 0.05, "{unbalanced}");
        assert_eq!(work(&by_work, 0), by_work.slabs[0].load);
        assert_eq!(load(Kind::EXCLUDED, cost), 0);
        assert_eq!(load(Kind::BOUNDARY, 0.17), 170);
    }

    /// The water has run to the far end: cut again from the plane counts, the slabs
    /// follow it and hold the cut `slabs` would make from the positions themselves.
    #[test]
    fn a_recut_from_plane_counts_follows_the_particles() {
        let g = grid(Vec3::new(4.0, 1.0, 1.0), 0.1);
        let before = lattice(4.0, 0.1);
        let d = fluid_slabs(&g, &before, 3).unwrap();
        let mut after = lattice(4.0, 0.1);
        after.extend(
            lattice(1.0, 0.1)
                .iter()
                .map(|p| *p + Vec3::new(3.0, 0.01, 0.01)),
        );
        let kind = vec![Kind::FLUID; after.len()];
        let planes = d.planes(&g, (&after, &kind));
        let held = (0..3).map(|r| {
            let mine = after.iter().filter(|p| d.owner(p.x) == r);
            mine.count() as u64 * FLUID_LOAD
        });
        assert!(needs_rebalance(held, DEFAULT_REBALANCE));
        let planes = Planes::from_words(&planes.to_words());
        let again = d.recut(&g, &planes).unwrap();
        let fresh = fluid_slabs(&g, &after, 3).unwrap();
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
        let err = fluid_slabs(&g, &pos, 6).unwrap_err();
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
        assert!(fluid_slabs(&g, &pos, 5).is_ok());
        assert_eq!(fluid_slabs(&g, &pos, 0), Err(DecomposeError::NoRanks));
        assert_eq!(fluid_slabs(&g, &[], 1), Err(DecomposeError::NoParticles));
    }

    /// Every particle has one owner, the slab whose planes hold it; each rank's owned
    /// particles plus the halos its neighbours send hold every particle within the halo
    /// width of its slab, and no more than a halo width beyond it.
    #[test]
    fn owners_halos_and_leavers_follow_the_slabs() {
        let g = grid(Vec3::new(4.0, 1.0, 1.0), 0.1);
        let pos = lattice(4.0, 0.05);
        let d = fluid_slabs(&g, &pos, 4).unwrap();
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
        // The slabs' width runs out (210 of 2 cells) before their efficiency does.
        assert_eq!(limit, 210);
        let at_limit = slab_efficiency(len, limit, halo);
        assert!(
            (at_limit - 1.0 / (1.0 + 2.0 * HALO_COST)).abs() < 0.01,
            "{at_limit}"
        );
        // 512 ranks do not fit as slabs; bisection in three axes (16 x 8 x 4) keeps 89%.
        let extent = Vec3::new(3.22, 1.0, 1.0);
        let bisection = bisection_efficiency(extent, 3, 512, halo);
        assert!((bisection - 0.89).abs() < 0.01, "{bisection}");
        assert!((bisection_efficiency(extent, 3, 1, halo) - 1.0).abs() < 1e-12);
        // Two ranks of a long box: bisection cuts x once, as a slab does.
        let two = bisection_efficiency(extent, 3, 2, halo);
        assert!((two - slab_efficiency(len, 2, halo)).abs() < 1e-9, "{two}");
    }
}
