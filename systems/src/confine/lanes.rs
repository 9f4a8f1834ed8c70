//! `confine` in SIMD lanes: the scalar loop's pairs and pair terms (`physics.rs`, over
//! `Real`), a vector at a time: the search over the cell's packed neighbourhood
//! (`packed.rs`), the pair pass from the columns by gathers.

use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::{gradient_factor, q_of};
use sluice_engine::{Grid, Params};

use super::Columns;
use crate::lanes::{Task, V, Wide, gather3, load_u32s};
use crate::packed::Scratch;

/// Boundary particles per task: each task enters the instruction set's code once.
const CHUNK: usize = 64;

pub fn confine<S: Wide>(
    s: S,
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    drho: &mut [f32],
) -> u64 {
    drho.par_chunks_mut(CHUNK)
        .enumerate()
        .map_init(Scratch::default, |scratch, (t, out)| {
            let first = t * CHUNK;
            s.run(Chunk {
                p,
                grid,
                cell_begin,
                c,
                first,
                out,
                scratch,
            })
        })
        .sum()
}

/// The boundary particles from `first` on: their density rates into `out`, and the
/// pairs they saw.
struct Chunk<'a> {
    p: &'a Params,
    grid: &'a Grid,
    cell_begin: &'a [u32],
    c: &'a Columns<'a>,
    first: usize,
    out: &'a mut [f32],
    scratch: &'a mut Scratch,
}

impl<S: Wide> Task<S> for Chunk<'_> {
    type Output = u64;

    #[inline(always)]
    fn call(self, s: S) -> u64 {
        let Chunk {
            p,
            grid,
            cell_begin,
            c,
            first,
            out,
            scratch,
        } = self;
        let mut pairs = 0;
        for (k, d) in out.iter_mut().enumerate() {
            let (rate, n) = particle(s, p, grid, cell_begin, c, first + k, scratch);
            *d = rate;
            pairs += n;
        }
        pairs
    }
}

#[inline(always)]
fn particle<S: Wide>(
    s: S,
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    a: usize,
    scratch: &mut Scratch,
) -> (f32, u64) {
    if super::cpu::is_halo(c, a) {
        return (0.0, 0);
    }
    let w = S::F32_LANES;
    let reach2 = 4.0 * p.h * p.h;
    let n = scratch.neighbours(s, (grid, cell_begin), (c.pos, c.key[a]), (a, reach2), false);
    // Padded with `a` itself: r_ab = 0 and v_ab = 0, a pair that adds exactly zero.
    let (hits, whole) = (&scratch.hits, n.div_ceil(w) * w);
    let lit = |x: f32| V::new(s, x);
    let inv_h = 1.0 / p.h;
    let m = lit(p.mass);
    let split = |v: Vec3| [lit(v.x), lit(v.y), lit(v.z)];
    let ([ax, ay, az], [vax, vay, vaz]) = (split(c.pos[a]), split(c.vel[a]));
    let mut d = lit(0.0);
    for chunk in hits[..whole].chunks_exact(w) {
        let b = load_u32s::<S>(chunk);
        let b3 = s.add_u32s(s.add_u32s(b, b), b);
        // SAFETY: hits and pads are sorted indices below the columns' length.
        let ([x, y, z], [vx, vy, vz]) = unsafe { (gather3(s, c.pos, b3), gather3(s, c.vel, b3)) };
        let (dx, dy, dz) = (ax - x, ay - y, az - z);
        let r2 = dx * dx + dy * dy + dz * dz;
        let fac = gradient_factor(p, q_of(r2, inv_h));
        let (vabx, vaby, vabz) = (vax - vx, vay - vy, vaz - vz);
        d = d + m * (vabx * (dx * fac) + vaby * (dy * fac) + vabz * (dz * fac));
    }
    (d.sum(), n as u64)
}
