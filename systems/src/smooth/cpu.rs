use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::kernel;
use sluice_engine::{Grid, Params};

use crate::neighbours::{Columns, cell_of, for_each_row};

/// XSPH for fluid particles `first..first + out.len()`:
/// v_a + eps sum_b (m / rho_ab) (v_b - v_a) W_ab over fluid neighbours. Boundary
/// neighbours are left out, as in DualSPHysics: their zero velocity would drag the
/// fluid along walls.
pub fn smooth(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    first: usize,
    out: &mut [Vec3],
) {
    let four_h2 = 4.0 * p.h * p.h;
    let ncells = grid.ncells();
    let k = 2.0 * p.mass * p.xsph_eps;
    out.par_iter_mut().enumerate().for_each(|(i, v)| {
        let a = first + i;
        let (pa, va, rhoa) = (c.pos[a], c.vel[a], c.rho[a]);
        let mut sum = Vec3::ZERO;
        for_each_row(grid, cell_begin, cell_of(grid, c.key[a]), ncells, |start, end| {
            for b in start..end {
                let r2 = (pa - c.pos[b]).length_squared();
                if r2 < four_h2 && b != a {
                    sum += (c.vel[b] - va) * (kernel(p, r2) / (rhoa + c.rho[b]));
                }
            }
        });
        *v = va + sum * k;
    });
}
