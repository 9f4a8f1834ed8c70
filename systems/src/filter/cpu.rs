use std::ops::Range;

use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::{kernel, pressure};
use sluice_engine::{Grid, Lanes, Params};

use crate::lanes::{Wide, Widths, by_width};
use crate::neighbours::{cell_of, hits, rows};

/// The sorted particle columns the filter reads.
pub struct Columns<'a> {
    pub pos: &'a [Vec3],
    pub rho: &'a [f32],
    pub key: &'a [u32],
}

/// Shepard: rho_a = sum_b m W_ab / sum_b (m / rho_b) W_ab over fluid neighbours, self
/// included, for the fluid particles `fluid`; the new densities go to `out`. `lanes`
/// picks the loop: `Scalar` this one, else `lanes.rs`'s vector twin.
pub fn filter(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    fluid: Range<usize>,
    out: &mut Vec<f32>,
    lanes: Lanes,
) {
    let work = Filter {
        p,
        grid,
        cell_begin,
        c,
        fluid,
        out,
    };
    by_width(lanes, work)
}

struct Filter<'a> {
    p: &'a Params,
    grid: &'a Grid,
    cell_begin: &'a [u32],
    c: &'a Columns<'a>,
    fluid: Range<usize>,
    out: &'a mut Vec<f32>,
}

impl Widths for Filter<'_> {
    type Output = ();

    fn scalar(self) {
        scalar(
            self.p,
            self.grid,
            self.cell_begin,
            self.c,
            self.fluid,
            self.out,
        )
    }

    fn wide<S: Wide>(self, s: S) {
        let Filter {
            p,
            grid,
            cell_begin,
            c,
            fluid,
            out,
        } = self;
        super::lanes::filter(s, p, grid, cell_begin, c, fluid, out)
    }
}

/// The scalar loop, the reference of the vector ones.
fn scalar(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    fluid: Range<usize>,
    out: &mut Vec<f32>,
) {
    let four_h2 = 4.0 * p.h * p.h;
    let ncells = grid.ncells();
    out.clear();
    out.par_extend(fluid.into_par_iter().map(|a| {
        let pa = c.pos[a];
        let (mut num, mut den) = (0.0f32, 0.0f32);
        for (start, end) in rows(grid, cell_begin, cell_of(grid, c.key[a]), ncells) {
            for (b, _, r2) in hits(c.pos, start, end, pa, four_h2) {
                let w = kernel(p, r2);
                num += w;
                den += w / c.rho[b];
            }
        }
        // The mass is common to every term and cancels.
        num / den
    }));
}

/// The EOS over a range: whoever changes densities keeps pressures consistent.
pub fn update_pressure(p: &Params, rho: &[f32], press: &mut [f32]) {
    press
        .par_iter_mut()
        .zip(rho.par_iter())
        .for_each(|(pr, &r)| *pr = pressure(p, r));
}
