use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::{
    diffusion_pair, diffusion_psi, gradient_factor, q_of, sound_speed, viscosity_pi, wendland,
};
use sluice_engine::{Grid, Params};

use sluice_engine::Lanes;

use super::DiffusionRule;
use super::lanes;
use crate::lanes::{Wide, Widths, by_width};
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
pub(super) struct Sums {
    pub acc: Vec3,
    pub drho: f32,
    pub visc_max: f32,
    pub vel_move: Vec3,
    pub pairs: u64,
}

impl Sums {
    /// What a halo particle `a` gets: no rates and no pairs (`Scope::halo`).
    #[inline(always)]
    pub fn of_halo(g: &Gather, a: usize) -> Option<Sums> {
        let halo = g.halo.get(a - g.first_fluid).copied().unwrap_or(false);
        halo.then(|| Sums {
            acc: Vec3::ZERO,
            drho: 0.0,
            visc_max: 0.0,
            vel_move: g.c.vel[a],
            pairs: 0,
        })
    }
}

/// Which fluid particles the loop computes, and what it adds to their continuity.
pub struct Scope<'a> {
    /// The first fluid particle's sorted index.
    pub first: usize,
    /// Density diffusion (PHYSICS.md, "Beyond the 2011 scheme"), summed over the same
    /// pairs as continuity; None: the 2011 scheme's loop, not one operation changed.
    pub diffusion: Option<DiffusionRule>,
    /// The lane width of the loop (`Scalar`: the reference loop below).
    pub lanes: Lanes,
    /// Per fluid particle (from `first`), whether it is another rank's halo: its rates
    /// are never used (`refresh` and `migrate` see to that, and zero keeps them out of
    /// dt), so they are left
    /// zero and its pairs uncounted, which its owner counts. Empty: every particle is
    /// this process's.
    pub halo: &'a [bool],
    /// Per fluid particle (from `first`), whether this sweep leaves its rates as they
    /// are: the other half of an interaction split around a refresh computes them
    /// (`Part`). Empty: the sweep computes every particle.
    pub leave: &'a [bool],
}

/// What the loop keeps from step to step.
#[derive(Default)]
pub struct Scratch {
    /// P / rho^2 and the sound speed of every particle, computed once a step for all
    /// its pairs.
    pressure_terms: Vec<[f32; 2]>,
}

/// `interact` with density diffusion when `scope.diffusion` has a rule.
pub fn interact_with(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    scope: &Scope,
    out: Rates,
    scratch: &mut Scratch,
) -> u64 {
    // P / rho^2 and the sound speed of every particle, once: each is read by ~170 pairs.
    let pressure_terms = &mut scratch.pressure_terms;
    pressure_terms.clear();
    pressure_terms.par_extend(
        c.rho
            .par_iter()
            .zip(c.press.par_iter())
            .map(|(&rho, &press)| [press / (rho * rho), sound_speed(p, rho)]),
    );
    let g = Gather {
        p,
        grid,
        cell_begin,
        c,
        terms: &pressure_terms[..],
        first_fluid: scope.first,
        rule: scope.diffusion.unwrap_or_default(),
        halo: scope.halo,
        leave: scope.leave,
    };
    // A separate instantiation with diffusion on: the loop without it stays the 2011
    // scheme's, operation for operation.
    let work = Sweep {
        g: &g,
        out,
        diffusion: scope.diffusion.is_some(),
    };
    by_width(scope.lanes, work)
}

struct Sweep<'a, 'b> {
    g: &'a Gather<'b>,
    out: Rates<'a>,
    diffusion: bool,
}

impl Widths for Sweep<'_, '_> {
    type Output = u64;

    fn scalar(self) -> u64 {
        match self.diffusion {
            false => sweep::<false>(self.g, self.out),
            true => sweep::<true>(self.g, self.out),
        }
    }

    fn wide<S: Wide>(self, s: S) -> u64 {
        match self.diffusion {
            false => lanes::sweep::<_, false>(s, self.g, self.out),
            true => lanes::sweep::<_, true>(s, self.g, self.out),
        }
    }
}

/// What every particle's gather reads.
#[derive(Clone, Copy)]
pub(super) struct Gather<'a> {
    pub p: &'a Params,
    pub grid: &'a Grid,
    pub cell_begin: &'a [u32],
    pub c: &'a Columns<'a>,
    pub terms: &'a [[f32; 2]],
    pub first_fluid: usize,
    /// Read only by the instantiations with diffusion.
    pub rule: DiffusionRule,
    /// `Scope::halo`.
    pub halo: &'a [bool],
    /// `Scope::leave`.
    pub leave: &'a [bool],
}

impl Gather<'_> {
    /// Whether this sweep leaves particle `a` to the other half of a split interaction.
    #[inline(always)]
    pub fn leaves(&self, a: usize) -> bool {
        self.leave
            .get(a - self.first_fluid)
            .copied()
            .unwrap_or(false)
    }
}

/// The scalar loop: one pair at a time, the reference every vector width is tested on.
fn sweep<const DIFFUSION: bool>(g: &Gather, out: Rates) -> u64 {
    let first = g.first_fluid;
    let fluid = out.acc.par_iter_mut().zip(out.drho.par_iter_mut());
    let fluid = fluid.zip(out.visc_max.par_iter_mut()).enumerate();
    if out.vel_move.is_empty() {
        fluid
            .map(|(i, ((acc, drho), visc_max))| {
                if g.leaves(first + i) {
                    return 0;
                }
                let s = particle::<false, DIFFUSION>(g, first + i);
                (*acc, *drho, *visc_max) = (s.acc, s.drho, s.visc_max);
                s.pairs
            })
            .sum()
    } else {
        fluid
            .zip(out.vel_move.par_iter_mut())
            .map(|((i, ((acc, drho), visc_max)), vel_move)| {
                if g.leaves(first + i) {
                    return 0;
                }
                let s = particle::<true, DIFFUSION>(g, first + i);
                (*acc, *drho, *visc_max, *vel_move) = (s.acc, s.drho, s.visc_max, s.vel_move);
                s.pairs
            })
            .sum()
    }
}

#[inline(always)]
fn particle<const XSPH: bool, const DIFFUSION: bool>(g: &Gather, a: usize) -> Sums {
    let Gather {
        p,
        grid,
        cell_begin,
        c,
        terms,
        first_fluid,
        rule,
        ..
    } = *g;
    if let Some(halo) = Sums::of_halo(g, a) {
        return halo;
    }
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let (m, eta2) = (p.mass, p.eta2);
    let (pa, va, rhoa) = (c.pos[a], c.vel[a], c.rho[a]);
    let [pra, ca] = terms[a];
    let up = p.dim as usize - 1;
    let mut f = Vec3::ZERO;
    let mut d = 0.0f32;
    let mut visc = 0.0f32;
    let mut xsph = Vec3::ZERO;
    let mut diffusion = 0.0f32;
    let mut near_wall = false;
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
            let pi = viscosity_pi(p, dvr, dvr_r2, ca, cb, inv_rab);
            f -= grad * (m * (prb + pra + pi));
            d += m * vab.dot(grad);
            // XSPH over fluid neighbours only (sorted after every boundary particle):
            // the walls' zero velocity would drag the fluid along them.
            if XSPH && b >= first_fluid {
                xsph -= vab * (wendland(p, q) * inv_rab);
            }
            if DIFFUSION {
                let boundary_b = b < first_fluid;
                near_wall |= boundary_b;
                // Boundary rows come first: a particle the rule leaves without diffusion
                // knows it before its first fluid pair, and skips the sums.
                let off = rule.none_near_walls && near_wall;
                if !off && (!boundary_b || rule.boundary_pairs) {
                    let psi = diffusion_psi(p, rhoa, rhob, dr[up], rule.hydrostatic);
                    diffusion += diffusion_pair(p, psi, dr.dot(grad), r2, rhob);
                }
            }
        }
    }
    let drho = if DIFFUSION && !(rule.none_near_walls && near_wall) {
        d + p.ddt_coef * diffusion
    } else {
        d
    };
    Sums {
        acc: f + Vec3::from_slice(&p.gravity[..3]),
        drho,
        visc_max: visc,
        // m / rho_ab = 2 m / (rho_a + rho_b).
        vel_move: va + xsph * (2.0 * m * p.xsph_eps),
        pairs,
    }
}
