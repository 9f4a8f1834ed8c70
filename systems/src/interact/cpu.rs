use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::{gradient_factor, q_of, sound_speed, wendland};
use sluice_engine::{Grid, Params};

use crate::neighbours::{cell_of, hits, rows};

/// The sorted particle columns the pair loop reads.
pub struct Columns<'a> {
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub rho: &'a [f32],
    pub press: &'a [f32],
    pub key: &'a [u32],
}

/// What the loop writes for the fluid particles.
pub struct Rates<'a> {
    pub acc: &'a mut [Vec3],
    pub drho: &'a mut [f32],
    pub visc_max: &'a mut [f32],
    /// The XSPH velocity; empty when XSPH is off.
    pub vel_move: &'a mut [Vec3],
}

/// One fluid particle's sums.
struct Sums {
    acc: Vec3,
    drho: f32,
    visc_max: f32,
    vel_move: Vec3,
    pairs: u64,
}

/// Eqs. 1-3 of PHYSICS.md (and XSPH when `out.vel_move` is not empty) for the fluid
/// particles `first..first + out.acc.len()`; returns the pairs closer than 2h they saw
/// (all neighbours, as DualSPHysics counts them).
///
/// One particle gathers from all its neighbours (no pair symmetry): the sums are in a
/// fixed order whatever the thread count, so runs are bit-identical with 1 or N
/// threads, and the loop is the GPU's. The pair terms are written symmetric in a and b,
/// so the force a feels from b is exactly minus the force b feels from a.
///
/// XSPH is summed here, over the same pairs, rather than in a system of its own (as
/// SPHysics does): a second sweep over the neighbours cost a third of the whole step.
pub fn interact(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    first: usize,
    out: Rates,
    pressure_terms: &mut Vec<[f32; 2]>,
) -> u64 {
    // P / rho^2 and the sound speed of every particle, once: each is read by ~170 pairs.
    pressure_terms.clear();
    pressure_terms.par_extend(
        c.rho
            .par_iter()
            .zip(c.press.par_iter())
            .map(|(&rho, &press)| [press / (rho * rho), sound_speed(p, rho)]),
    );
    let terms = &pressure_terms[..];
    let fluid = out.acc.par_iter_mut().zip(out.drho.par_iter_mut());
    let fluid = fluid.zip(out.visc_max.par_iter_mut()).enumerate();
    if out.vel_move.is_empty() {
        fluid
            .map(|(i, ((acc, drho), visc_max))| {
                let s = particle::<false>(p, grid, cell_begin, c, terms, first, first + i);
                (*acc, *drho, *visc_max) = (s.acc, s.drho, s.visc_max);
                s.pairs
            })
            .sum()
    } else {
        fluid
            .zip(out.vel_move.par_iter_mut())
            .map(|((i, ((acc, drho), visc_max)), vel_move)| {
                let s = particle::<true>(p, grid, cell_begin, c, terms, first, first + i);
                (*acc, *drho, *visc_max, *vel_move) = (s.acc, s.drho, s.visc_max, s.vel_move);
                s.pairs
            })
            .sum()
    }
}

#[inline(always)]
fn particle<const XSPH: bool>(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    terms: &[[f32; 2]],
    first_fluid: usize,
    a: usize,
) -> Sums {
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let (m, eta2) = (p.mass, p.eta2);
    let visc_k = -p.alpha * p.h;
    let (pa, va, rhoa) = (c.pos[a], c.vel[a], c.rho[a]);
    let [pra, ca] = terms[a];
    let mut f = Vec3::ZERO;
    let mut d = 0.0f32;
    let mut visc = 0.0f32;
    let mut xsph = Vec3::ZERO;
    let mut pairs = 0u64;
    let cell = cell_of(grid, c.key[a]);
    let boundary = rows(grid, cell_begin, cell, 0);
    let fluid = rows(grid, cell_begin, cell, grid.ncells());
    for (start, end) in boundary.chain(fluid) {
        for (b, dr, r2) in hits(c.pos, start, end, pa, four_h2) {
            if b == a {
                continue;
            }
            pairs += 1;
            let q = q_of(r2, inv_h);
            let grad = dr * gradient_factor(p, q);
            let rhob = c.rho[b];
            let [prb, cb] = terms[b];
            let vab = va - c.vel[b];
            let dvr = vab.dot(dr);
            let dvr_r2 = dvr / (r2 + eta2);
            visc = visc.max(dvr_r2.abs());
            // One division serves viscosity and XSPH.
            let inv_rab = 1.0 / (rhoa + rhob);
            let pi = if dvr < 0.0 {
                visc_k * (ca + cb) * dvr_r2 * inv_rab
            } else {
                0.0
            };
            f -= grad * (m * (prb + pra + pi));
            d += m * vab.dot(grad);
            // XSPH over fluid neighbours only (sorted after every boundary particle):
            // the walls' zero velocity would drag the fluid along them.
            if XSPH && b >= first_fluid {
                xsph -= vab * (wendland(p, q) * inv_rab);
            }
        }
    }
    Sums {
        acc: f + Vec3::from_slice(&p.gravity[..3]),
        drho: d,
        visc_max: visc,
        // m / rho_ab = 2 m / (rho_a + rho_b).
        vel_move: va + xsph * (2.0 * m * p.xsph_eps),
        pairs,
    }
}
