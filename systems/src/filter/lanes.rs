//! The Shepard filter in SIMD lanes: the scalar loop's kernel sums, a vector of
//! neighbours at a time: found in the cell's packed neighbourhood (`packed.rs`), read
//! from the position column by gathers.

use std::ops::Range;

use rayon::prelude::*;
use sluice_engine::physics::wendland;
use sluice_engine::real::Real;
use sluice_engine::{Grid, Params};

use super::Columns;
use crate::lanes::{Task, V, Wide, gather3, load_u32s};
use crate::packed::Scratch;

/// Fluid particles per task: each task enters the instruction set's code once.
const CHUNK: usize = 64;

pub fn filter<S: Wide>(
    s: S,
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    fluid: Range<usize>,
    out: &mut Vec<f32>,
) {
    out.clear();
    out.resize(fluid.len(), 0.0);
    out.par_chunks_mut(CHUNK)
        .enumerate()
        .for_each_init(Scratch::default, |scratch, (t, rho)| {
            let first = fluid.start + t * CHUNK;
            s.run(Chunk {
                p,
                grid,
                cell_begin,
                c,
                first,
                rho,
                scratch,
            })
        });
}

/// The fluid particles from `first` on: their filtered densities into `rho`.
struct Chunk<'a> {
    p: &'a Params,
    grid: &'a Grid,
    cell_begin: &'a [u32],
    c: &'a Columns<'a>,
    first: usize,
    rho: &'a mut [f32],
    scratch: &'a mut Scratch,
}

impl<S: Wide> Task<S> for Chunk<'_> {
    type Output = ();

    #[inline(always)]
    fn call(self, s: S) {
        let Chunk {
            p,
            grid,
            cell_begin,
            c,
            first,
            rho,
            scratch,
        } = self;
        for (k, r) in rho.iter_mut().enumerate() {
            *r = particle(s, p, grid, cell_begin, c, first + k, scratch);
        }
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
) -> f32 {
    let w = S::F32_LANES;
    let reach2 = 4.0 * p.h * p.h;
    let n = scratch.neighbours(s, (grid, cell_begin), (c.pos, c.key[a]), (a, reach2), false);
    let (hits, whole) = (&scratch.hits, n.div_ceil(w) * w);
    let lit = |x: f32| V::new(s, x);
    let pa = c.pos[a];
    let (ax, ay, az) = (lit(pa.x), lit(pa.y), lit(pa.z));
    let (mut num, mut den) = (lit(0.0), lit(0.0));
    for (i, chunk) in hits[..whole].chunks_exact(w).enumerate() {
        let b = load_u32s::<S>(chunk);
        let b3 = s.add_u32s(s.add_u32s(b, b), b);
        // SAFETY: hits and pads are sorted indices below the columns' length.
        let [x, y, z] = unsafe { gather3(s, c.pos, b3) };
        // SAFETY: the same indices, in the density column.
        let rhob = V {
            s,
            v: unsafe { s.gather(c.rho, b) },
        };
        let (dx, dy, dz) = (ax - x, ay - y, az - z);
        let r2 = dx * dx + dy * dy + dz * dz;
        // `kernel`'s q (a division), without its reach test: every hit is inside 2h,
        // and at q = 2 the kernel is 0 either way.
        let kw = wendland(p, r2.sqrt() / lit(p.h));
        // The pads are `a` itself, whose own term is added once below, not per pad.
        let real = s.less_than_u32s(s.iota(), s.splat_u32s((n - i * w) as u32));
        num = num + kw.or_zero(real);
        den = den + (kw / rhob).or_zero(real);
    }
    // The particle's own term (r = 0), as the scalar loop has it among its hits.
    let own = wendland(p, 0.0);
    // The mass is common to every term and cancels.
    (own + num.sum()) / (own / c.rho[a] + den.sum())
}
