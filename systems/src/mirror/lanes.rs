//! `mirror` in SIMD lanes: each ghost node's corrected-kernel system summed a vector of
//! fluid neighbours at a time (the scalar `Fluid::gather`'s terms, `physics.rs`'s
//! formulas over `Real`), then solved as the scalar loop solves it.

use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::{gradient_factor, pressure, q_of, wendland};

use super::{Bound, Fluid, System};
use crate::lanes::{Task, V, Wide, gather3, load_u32s};
use crate::neighbours::rows;
use crate::packed::{Scratch, search};

/// Boundary particles per task: each task enters the instruction set's code once.
const CHUNK: usize = 64;

pub fn mirror<S: Wide>(s: S, fluid: &Fluid, ghost: &[Vec3], bound: Bound) {
    let rho = bound.rho.par_chunks_mut(CHUNK);
    let press = bound.press.par_chunks_mut(CHUNK);
    rho.zip(press)
        .zip(bound.drho.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each_init(Scratch::default, |scratch, (t, ((rho, press), drho))| {
            let first = t * CHUNK;
            let ghost = &ghost[first..first + rho.len()];
            s.run(Chunk {
                fluid,
                first,
                ghost,
                rho,
                press,
                drho,
                scratch,
            });
        });
}

/// The boundary particles from `first` on: the density, pressure and rate of each one
/// with a ghost offset.
struct Chunk<'a, 'f> {
    fluid: &'a Fluid<'f>,
    first: usize,
    ghost: &'a [Vec3],
    rho: &'a mut [f32],
    press: &'a mut [f32],
    drho: &'a mut [f32],
    scratch: &'a mut Scratch,
}

impl<S: Wide> Task<S> for Chunk<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn call(self, s: S) {
        let f = self.fluid;
        for (k, &n) in self.ghost.iter().enumerate() {
            if n == Vec3::ZERO {
                continue;
            }
            let a = gather(s, f, f.pos[self.first + k] + n, self.scratch);
            self.rho[k] = f.density_from(a, n);
            self.press[k] = pressure(f.p, self.rho[k]);
            self.drho[k] = 0.0;
        }
    }
}

/// `Fluid::gather` at the ghost node `at`, in lanes.
#[inline(always)]
fn gather<S: Wide>(s: S, f: &Fluid, at: Vec3, scratch: &mut Scratch) -> System {
    let w = S::F32_LANES;
    let p = f.p;
    let dim = p.dim as usize;
    let cell = f.grid.coords(at);
    let own = scratch
        .packed
        .around(f.grid.linear(cell), usize::MAX, f.pos, || {
            rows(f.grid, f.cell_begin, cell, f.grid.ncells())
        });
    let hits = &mut scratch.hits;
    let n = search(s, &scratch.packed, at, own, 4.0 * p.h * p.h, hits);
    // Pads are the first fluid particle, their kernel masked to zero below.
    let whole = n.div_ceil(w) * w;
    hits[n..whole].fill(f.first_fluid as u32);
    let lit = |x: f32| V::new(s, x);
    let (m, inv_h) = (lit(p.mass), 1.0 / p.h);
    let g = [lit(at.x), lit(at.y), lit(at.z)];
    let first = s.splat_u32s(f.first_fluid as u32);
    let mut acc = [[lit(0.0); 5]; 4];
    for (i, chunk) in hits[..whole].chunks_exact(w).enumerate() {
        let b = load_u32s::<S>(chunk);
        let b3 = s.add_u32s(s.add_u32s(b, b), b);
        // SAFETY: hits and pads are sorted indices of fluid particles, below the
        // position column's length and at or past `first_fluid`, so b - first_fluid is
        // inside the fluid's densities.
        let (pb, rhob) = unsafe {
            let rho = s.gather(f.rho, s.sub_u32s(b, first));
            (gather3(s, f.pos, b3), V { s, v: rho })
        };
        let dr = [g[0] - pb[0], g[1] - pb[1], g[2] - pb[2]];
        let r2 = dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
        let q = q_of(r2, inv_h);
        let real = s.less_than_u32s(s.iota(), s.splat_u32s((n - i * w) as u32));
        let kw = wendland(p, q).or_zero(real);
        let fac = gradient_factor(p, q).or_zero(real);
        let grad = [dr[0] * fac, dr[1] * fac, dr[2] * fac];
        let v = m / rhob;
        let vw = v * kw;
        acc[0][0] = acc[0][0] + vw;
        acc[0][dim + 1] = acc[0][dim + 1] + m * kw;
        for i in 0..dim {
            acc[0][i + 1] = acc[0][i + 1] - vw * dr[i];
        }
        for j in 0..dim {
            let vg = v * grad[j];
            acc[j + 1][0] = acc[j + 1][0] + vg;
            acc[j + 1][dim + 1] = acc[j + 1][dim + 1] + m * grad[j];
            for i in 0..dim {
                acc[j + 1][i + 1] = acc[j + 1][i + 1] - vg * dr[i];
            }
        }
    }
    acc.map(|row| row.map(V::sum))
}
