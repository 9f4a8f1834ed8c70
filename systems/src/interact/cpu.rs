use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::sound_speed;
use sluice_engine::{Grid, Params};

use crate::neighbours::{Columns, cell_of, for_each_row};

/// What the loop writes for a contiguous range of particles (the fluid ones).
pub struct Rates<'a> {
    pub acc: &'a mut [Vec3],
    pub drho: &'a mut [f32],
    pub visc_max: &'a mut [f32],
}

/// Eqs. 1-3 of PHYSICS.md for fluid particles `first..first + out.acc.len()`; returns
/// the pairs closer than 2h they saw (all neighbours, as DualSPHysics counts them).
///
/// One particle gathers from all its neighbours (no pair symmetry): the sums are in a
/// fixed order whatever the thread count, so runs are bit-identical with 1 or N
/// threads, and the loop is the GPU's. The pair terms are written symmetric in a and b,
/// so the force a feels from b is exactly minus the force b feels from a.
pub fn interact(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    first: usize,
    out: Rates,
) -> u64 {
    let gravity = Vec3::from_slice(&p.gravity[..3]);
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let (kf, m, eta2) = (p.kernel_f, p.mass, p.eta2);
    let visc_k = -p.alpha * p.h;
    let ncells = grid.ncells();
    out.acc
        .par_iter_mut()
        .zip(out.drho.par_iter_mut())
        .zip(out.visc_max.par_iter_mut())
        .enumerate()
        .map(|(i, ((acc, drho), visc_max))| {
            let a = first + i;
            let (pa, va, rhoa) = (c.pos[a], c.vel[a], c.rho[a]);
            let pra = c.press[a] / (rhoa * rhoa);
            let ca = sound_speed(p, rhoa);
            let mut f = Vec3::ZERO;
            let mut d = 0.0f32;
            let mut visc = 0.0f32;
            let mut pairs = 0u64;
            let mut visit = |start: usize, end: usize| {
                for b in start..end {
                    let dr = pa - c.pos[b];
                    let r2 = dr.length_squared();
                    if r2 >= four_h2 || b == a {
                        continue;
                    }
                    pairs += 1;
                    let t = 1.0 - 0.5 * r2.sqrt() * inv_h;
                    let grad = dr * (kf * t * t * t);
                    let rhob = c.rho[b];
                    let vab = va - c.vel[b];
                    let dvr = vab.dot(dr);
                    let dvr_r2 = dvr / (r2 + eta2);
                    visc = visc.max(dvr_r2.abs());
                    let pi = if dvr < 0.0 {
                        visc_k * (ca + sound_speed(p, rhob)) * dvr_r2 / (rhoa + rhob)
                    } else {
                        0.0
                    };
                    f -= grad * (m * (c.press[b] / (rhob * rhob) + pra + pi));
                    d += m * vab.dot(grad);
                }
            };
            let cell = cell_of(grid, c.key[a]);
            for_each_row(grid, cell_begin, cell, 0, &mut visit);
            for_each_row(grid, cell_begin, cell, ncells, &mut visit);
            *acc = f + gravity;
            *drho = d;
            *visc_max = visc;
            pairs
        })
        .sum()
}
