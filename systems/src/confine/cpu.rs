use rayon::prelude::*;
use sluice_engine::{Grid, Params};

use crate::neighbours::{Columns, cell_of, hits, rows};

/// Continuity (eq. 3) for boundary particles `0..drho.len()` over their fluid
/// neighbours; returns the pairs seen (fluid neighbours, as DualSPHysics counts them).
/// Boundary-boundary pairs are skipped: both ends are fixed, so v_ab = 0.
pub fn confine(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    drho: &mut [f32],
    visc_max: &mut [f32],
) -> u64 {
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let (kf, m, eta2) = (p.kernel_f, p.mass, p.eta2);
    let ncells = grid.ncells();
    drho.par_iter_mut()
        .zip(visc_max.par_iter_mut())
        .enumerate()
        .map(|(a, (drho, visc_max))| {
            let (pa, va) = (c.pos[a], c.vel[a]);
            let mut d = 0.0f32;
            let mut visc = 0.0f32;
            let mut pairs = 0u64;
            let cell = cell_of(grid, c.key[a]);
            for (start, end) in rows(grid, cell_begin, cell, ncells) {
                for (b, dr, r2) in hits(c.pos, start, end, pa, four_h2) {
                    pairs += 1;
                    let t = 1.0 - 0.5 * r2.sqrt() * inv_h;
                    let grad = dr * (kf * t * t * t);
                    let vab = va - c.vel[b];
                    visc = visc.max((vab.dot(dr) / (r2 + eta2)).abs());
                    d += m * vab.dot(grad);
                }
            }
            *drho = d;
            *visc_max = visc;
            pairs
        })
        .sum()
}
