//! The lattice stage: the bodies placed on the lattice of a spacing, and the exact
//! number of particles each one will make, without making them.
//!
//! Counting does not visit the points: the owner of a point changes only where one of
//! the bodies' tests does (`Placed::breaks`), so the lattice is cut along those indices
//! into blocks of one owner each, and a block counts its size. That costs the same at
//! any dp, which is what lets the resolution try several spacings for a count.

use std::path::Path;

use super::boxes::{Lattice, Placed, Shape, owner};
use crate::error::SceneError;
use crate::scene::model::{Body, Scene};
use crate::scene::{check, derive};

/// The bodies of a scene on the lattice of one spacing.
pub struct Placement {
    pub dim: usize,
    pub placed: Vec<Placed>,
    /// Lattice points the bodies' boxes span, walls' layers included, and the points of
    /// `Points` bodies: what building visits, and a bound on the particles it makes.
    pub lattice_points: u64,
}

/// What the bodies of a placement make.
#[derive(Clone, Debug, PartialEq)]
pub struct Counts {
    /// Particles of each body, in the scene's order.
    pub per_body: Vec<usize>,
    /// The lattice box each body's particles fill (lo above hi where it owns no point).
    pub extent: Vec<Lattice>,
    pub fluid: usize,
    pub boundary: usize,
}

/// The positions of a `Points` body; none for any other.
pub fn points_of(body: &Body) -> &[Vec<f32>] {
    match body {
        Body::Points { positions, .. } => positions,
        _ => &[],
    }
}

/// Places a checked scene's bodies at spacing `dp`, enforcing the limits on the
/// lattice's size before anything is counted or allocated.
pub fn place(scene: &Scene, path: &Path, dp: f32) -> Result<Placement, SceneError> {
    let dim = scene.dimension as usize;
    check::domain_span(scene, path, dp)?;
    let v3 = |v: &[f32]| derive::v3(v, dim);
    let placed: Vec<Placed> = scene
        .bodies
        .iter()
        .map(|b| {
            let lattice = match b.bounds() {
                Some((min, max)) => Lattice::new(v3(min), v3(max), dp, dim),
                None => Lattice::EMPTY,
            };
            Placed::new(Shape::of(b), lattice, b.layers(), dim)
        })
        .collect();
    let domain = Lattice::new(v3(&scene.domain.min), v3(&scene.domain.max), dp, dim);
    let outside = placed.iter().position(|b| {
        b.shape != Shape::Points && !(domain.contains(b.outer.lo) && domain.contains(b.outer.hi))
    });
    check::walls_inside(scene, path, dp, outside)?;
    let total: u128 = placed.iter().map(|p| p.outer.points()).sum::<u128>()
        + scene
            .bodies
            .iter()
            .map(|b| points_of(b).len() as u128)
            .sum::<u128>();
    check::lattice_points(path, dp, total)?;
    Ok(Placement {
        dim,
        placed,
        lattice_points: total as u64,
    })
}

impl Placement {
    /// The particles each body makes, as `build` makes them.
    pub fn count(&self, scene: &Scene) -> Counts {
        let on_lattice = || self.placed.iter().filter(|b| b.shape != Shape::Points);
        let cuts: [Vec<i64>; 3] = std::array::from_fn(|a| {
            let mut c: Vec<i64> = on_lattice().flat_map(|b| b.breaks(a)).collect();
            c.sort_unstable();
            c.dedup();
            c
        });
        let mut per_body = vec![0usize; self.placed.len()];
        let mut extent = vec![
            Lattice {
                lo: [i64::MAX; 3],
                hi: [i64::MIN; 3]
            };
            self.placed.len()
        ];
        for (i, b) in self.placed.iter().enumerate() {
            if b.shape != Shape::Points && b.outer.points() > 0 {
                // The body's own breaks hold its outer box's ends, so these slices
                // tile the box exactly.
                let spans: [Vec<(i64, i64)>; 3] = std::array::from_fn(|a| {
                    let (lo, end) = (b.outer.lo[a], b.outer.hi[a] + 1);
                    let c = &cuts[a];
                    let (s, e) = (
                        c.partition_point(|&x| x < lo),
                        c.partition_point(|&x| x <= end),
                    );
                    c[s..e].windows(2).map(|w| (w[0], w[1])).collect()
                });
                for &(z0, z1) in &spans[2] {
                    for &(y0, y1) in &spans[1] {
                        for &(x0, x1) in &spans[0] {
                            if owner(&self.placed, [x0, y0, z0], self.dim) != Some(i) {
                                continue;
                            }
                            per_body[i] += ((x1 - x0) * (y1 - y0) * (z1 - z0)) as usize;
                            let e = &mut extent[i];
                            for (a, (s, t)) in
                                [(x0, x1), (y0, y1), (z0, z1)].into_iter().enumerate()
                            {
                                e.lo[a] = e.lo[a].min(s);
                                e.hi[a] = e.hi[a].max(t - 1);
                            }
                        }
                    }
                }
            }
            per_body[i] += points_of(&scene.bodies[i]).len();
        }
        let boundary: usize = self
            .placed
            .iter()
            .zip(&per_body)
            .filter(|(b, _)| b.shape.is_boundary())
            .map(|(_, c)| c)
            .sum();
        let fluid = per_body.iter().sum::<usize>() - boundary;
        Counts {
            per_body,
            extent,
            fluid,
            boundary,
        }
    }
}
