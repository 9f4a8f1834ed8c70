//! The interaction in SIMD lanes: the same pairs and the same pair terms as
//! `cpu.rs`'s scalar loop (the formulas are `physics.rs`'s, over `Real`), a vector of
//! candidates or of pairs at a time.
//!
//! A particle's gather is two passes. The search tests a vector of candidates against
//! 2h at once, from its cell's neighbourhood packed into x/y/z columns (`packed.rs`,
//! once for all the particles of the cell), and packs the hits' indices into a list
//! (`Wide::compress`: no branch per candidate, where the scalar loop mispredicts about
//! one in four). The pair pass then takes the hits a vector at a
//! time, gathers their columns, and sums every term lane by lane; the lanes are added
//! at the end. So the sums depend on the lane width, not on the thread count.

use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::{
    diffusion_pair, diffusion_psi, gradient_factor, q_of, viscosity_pi, wendland,
};

use super::cpu::{Gather, Rates, Sums};
use crate::lanes::{Task, V, Wide, gather3, load_u32s};
use crate::packed::Scratch;

/// Particles per task: each task enters the instruction set's code once.
const CHUNK: usize = 64;

/// The sweep over every fluid particle on the lanes of `s`.
pub fn sweep<S: Wide, const DIFFUSION: bool>(s: S, g: &Gather, out: Rates) -> u64 {
    if out.vel_move.is_empty() {
        sweep_as::<S, false, DIFFUSION>(s, g, out)
    } else {
        sweep_as::<S, true, DIFFUSION>(s, g, out)
    }
}

fn sweep_as<S: Wide, const XSPH: bool, const DIFFUSION: bool>(s: S, g: &Gather, out: Rates) -> u64 {
    // Without XSPH every chunk gets an empty velocity slice, so one zip serves both.
    let moved: Vec<&mut [Vec3]> = if XSPH {
        out.vel_move.chunks_mut(CHUNK).collect()
    } else {
        (0..out.acc.len().div_ceil(CHUNK))
            .map(|_| &mut [][..])
            .collect()
    };
    let acc = out.acc.par_chunks_mut(CHUNK);
    let drho = out.drho.par_chunks_mut(CHUNK);
    acc.zip(drho)
        .zip(out.visc_max.par_chunks_mut(CHUNK))
        .zip(moved)
        .enumerate()
        .map_init(
            Scratch::default,
            |scratch, (t, (((acc, drho), visc), moved))| {
                s.run(Chunk::<XSPH, DIFFUSION> {
                    g,
                    t,
                    acc,
                    drho,
                    visc,
                    moved,
                    scratch,
                })
            },
        )
        .sum()
}

/// The `t`-th chunk of fluid particles: their rates (acc, drho, visc_max, and vel_move
/// with XSPH) and the pairs they saw.
struct Chunk<'a, 'g, const XSPH: bool, const DIFFUSION: bool> {
    g: &'a Gather<'g>,
    t: usize,
    acc: &'a mut [Vec3],
    drho: &'a mut [f32],
    visc: &'a mut [f32],
    /// Empty without XSPH.
    moved: &'a mut [Vec3],
    scratch: &'a mut Scratch,
}

impl<S: Wide, const XSPH: bool, const DIFFUSION: bool> Task<S> for Chunk<'_, '_, XSPH, DIFFUSION> {
    type Output = u64;

    #[inline(always)]
    fn call(self, s: S) -> u64 {
        let Chunk {
            acc,
            drho,
            visc,
            moved,
            ..
        } = self;
        let mut pairs = 0;
        for k in 0..acc.len() {
            let a = self.g.first_fluid + self.t * CHUNK + k;
            if self.g.leaves(a) {
                continue;
            }
            let r = particle::<S, XSPH, DIFFUSION>(s, self.g, a, self.scratch);
            (acc[k], drho[k], visc[k]) = (r.acc, r.drho, r.visc_max);
            if XSPH {
                moved[k] = r.vel_move;
            }
            pairs += r.pairs;
        }
        pairs
    }
}

#[inline(always)]
fn particle<S: Wide, const XSPH: bool, const DIFFUSION: bool>(
    s: S,
    g: &Gather,
    a: usize,
    scratch: &mut Scratch,
) -> Sums {
    if let Some(halo) = Sums::of_halo(g, a) {
        return halo;
    }
    let w = S::F32_LANES;
    let reach2 = 4.0 * g.p.h * g.p.h;
    let cells = (g.grid, g.cell_begin);
    let n = scratch.neighbours(s, cells, (g.c.pos, g.c.key[a]), (a, reach2), true);
    // Padded with `a` itself: its pair with itself has r_ab = 0 and v_ab = 0, so every
    // term it adds is exactly zero.
    let (hits, whole) = (&scratch.hits, n.div_ceil(w) * w);

    let (p, c, rule) = (g.p, g.c, g.rule);
    let lit = |x: f32| V::new(s, x);
    let inv_h = 1.0 / p.h;
    let (m, eta2) = (lit(p.mass), lit(p.eta2));
    let (va, rhoa) = (c.vel[a], lit(c.rho[a]));
    let [pra, ca] = g.terms[a];
    let (pra, ca) = (lit(pra), lit(ca));
    let (ax, ay, az) = (lit(c.pos[a].x), lit(c.pos[a].y), lit(c.pos[a].z));
    let (vax, vay, vaz) = (lit(va.x), lit(va.y), lit(va.z));
    let vel: &[f32] = bytemuck::cast_slice(c.vel);
    let terms: &[f32] = bytemuck::cast_slice(g.terms);
    let first = s.splat_u32s(g.first_fluid as u32);
    // Boundary rows come first: with the rule that leaves a particle near a wall
    // without diffusion, its first hit says.
    let off = rule.none_near_walls && n > 0 && (hits[0] as usize) < g.first_fluid;
    let diffuse = DIFFUSION && !off;

    let zero = lit(0.0);
    let (mut fx, mut fy, mut fz, mut d, mut visc) = (zero, zero, zero, zero, zero);
    let (mut xx, mut xy, mut xz, mut diffusion) = (zero, zero, zero, zero);
    for chunk in hits[..whole].chunks_exact(w) {
        let b = load_u32s::<S>(chunk);
        let b2 = s.add_u32s(b, b);
        let b3 = s.add_u32s(b2, b);
        let at = |data: &[f32], index| V {
            s,
            // SAFETY: every hit and pad is a particle's sorted index b < len, so b,
            // 2b + 1 and 3b + 2 are inside the position, term and velocity columns
            // (`data` starts at most 2 floats into them).
            v: unsafe { s.gather(data, index) },
        };
        // SAFETY: as above, for the position column.
        let [bx, by, bz] = unsafe { gather3(s, c.pos, b3) };
        let dx = ax - bx;
        let dy = ay - by;
        let dz = az - bz;
        let r2 = dx * dx + dy * dy + dz * dz;
        let q = q_of(r2, inv_h);
        let fac = gradient_factor(p, q);
        let (gx, gy, gz) = (dx * fac, dy * fac, dz * fac);
        let rhob = at(c.rho, b);
        let prb = at(terms, b2);
        let cb = at(&terms[1..], b2);
        let vabx = vax - at(vel, b3);
        let vaby = vay - at(&vel[1..], b3);
        let vabz = vaz - at(&vel[2..], b3);
        let dvr = vabx * dx + vaby * dy + vabz * dz;
        let dvr_r2 = dvr / (r2 + eta2);
        visc = visc.max(dvr_r2.abs());
        let inv_rab = lit(1.0) / (rhoa + rhob);
        let pi = viscosity_pi(p, dvr, dvr_r2, ca, cb, inv_rab);
        let coef = m * (prb + pra + pi);
        fx = fx - gx * coef;
        fy = fy - gy * coef;
        fz = fz - gz * coef;
        d = d + m * (vabx * gx + vaby * gy + vabz * gz);
        let fluid = s.greater_than_or_equal_u32s(b, first);
        if XSPH {
            let k = wendland(p, q) * inv_rab;
            xx = xx - (vabx * k).or_zero(fluid);
            xy = xy - (vaby * k).or_zero(fluid);
            xz = xz - (vabz * k).or_zero(fluid);
        }
        if diffuse {
            let up = if p.dim == 2 { dy } else { dz };
            let psi = diffusion_psi(p, rhoa, rhob, up, rule.hydrostatic);
            let term = diffusion_pair(p, psi, dx * gx + dy * gy + dz * gz, r2, rhob);
            diffusion = diffusion
                + if rule.boundary_pairs {
                    term
                } else {
                    term.or_zero(fluid)
                };
        }
    }
    let f = Vec3::new(fx.sum(), fy.sum(), fz.sum());
    let xsph = Vec3::new(xx.sum(), xy.sum(), xz.sum());
    let drho = if diffuse {
        d.sum() + p.ddt_coef * diffusion.sum()
    } else {
        d.sum()
    };
    Sums {
        acc: f + Vec3::from_slice(&p.gravity[..3]),
        drho,
        visc_max: visc.max_lane(),
        vel_move: va + xsph * (2.0 * p.mass * p.xsph_eps),
        pairs: n as u64,
    }
}
