use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::{gradient_factor, q_of};
use sluice_engine::{Grid, Lanes, Params};

use crate::lanes::{Wide, Widths, by_width};
use crate::neighbours::{cell_of, hits, rows};

/// The sorted particle columns the boundary's pair loop reads.
pub struct Columns<'a> {
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub key: &'a [u32],
    /// Per boundary particle, whether it is another rank's halo (`interact::Scope::halo`):
    /// its rate is left zero and its pairs uncounted. Empty: none is.
    pub halo: &'a [bool],
}

/// Whether boundary particle `a` is halo (`Columns::halo`).
#[inline(always)]
pub(super) fn is_halo(c: &Columns, a: usize) -> bool {
    c.halo.get(a).copied().unwrap_or(false)
}

/// Continuity (eq. 3) for boundary particles `0..drho.len()` over their fluid
/// neighbours; returns the pairs seen (fluid neighbours, as DualSPHysics counts them).
/// Boundary-boundary pairs are skipped: both ends are fixed, so v_ab = 0. The viscous dt
/// limit needs nothing from here: its |v_ab . r_ab| / (r^2 + eta^2) over a boundary
/// particle's pairs is the same over the fluid particles' pairs with it, which
/// `interact` takes.
///
/// `lanes` picks the loop: `Scalar` this one, else `lanes.rs`'s vector twin.
pub fn confine(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    drho: &mut [f32],
    lanes: Lanes,
) -> u64 {
    let work = Confine {
        p,
        grid,
        cell_begin,
        c,
        drho,
    };
    by_width(lanes, work)
}

struct Confine<'a> {
    p: &'a Params,
    grid: &'a Grid,
    cell_begin: &'a [u32],
    c: &'a Columns<'a>,
    drho: &'a mut [f32],
}

impl Widths for Confine<'_> {
    type Output = u64;

    fn scalar(self) -> u64 {
        scalar(self.p, self.grid, self.cell_begin, self.c, self.drho)
    }

    fn wide<S: Wide>(self, s: S) -> u64 {
        super::lanes::confine(s, self.p, self.grid, self.cell_begin, self.c, self.drho)
    }
}

/// The scalar loop, the reference of the vector ones.
fn scalar(p: &Params, grid: &Grid, cell_begin: &[u32], c: &Columns, drho: &mut [f32]) -> u64 {
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let m = p.mass;
    let ncells = grid.ncells();
    drho.par_iter_mut()
        .enumerate()
        .map(|(a, drho)| {
            if is_halo(c, a) {
                *drho = 0.0;
                return 0;
            }
            let (pa, va) = (c.pos[a], c.vel[a]);
            let mut d = 0.0f32;
            let mut pairs = 0u64;
            let cell = cell_of(grid, c.key[a]);
            for (start, end) in rows(grid, cell_begin, cell, ncells) {
                for (b, dr, r2) in hits(c.pos, start, end, pa, four_h2) {
                    pairs += 1;
                    let grad = dr * gradient_factor(p, q_of(r2, inv_h));
                    let vab = va - c.vel[b];
                    d += m * vab.dot(grad);
                }
            }
            *drho = d;
            pairs
        })
        .sum()
}
