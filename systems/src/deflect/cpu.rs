use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::{Grid, Params};

use crate::neighbours::{cell_of, hits, rows};

/// A wall particle within this many dp of a fluid particle can deflect it.
pub const REACH: f32 = 1.25;
/// Only wall particles whose ghost offset is shorter than this many dp deflect: the
/// first layer (its offset is one dp; the second layer's three).
pub const FIRST_LAYER: f32 = 1.75;
/// A fluid particle is deflected once its distance from a first-layer particle along
/// that particle's normal is under this fraction of the offset (0.75 dp: at rest it is
/// one dp).
pub const CLOSING: f32 = 0.75;
/// Normal components at or under this times dp are no axis of the wall.
pub const AXIS: f32 = 0.001;

/// What the correction reads: the constants, the cell table, the sorted positions and
/// velocities (a wall particle's velocity is its motion's) and the ghost offsets, whose
/// direction is the wall's normal, pointing into the fluid.
pub struct Walls<'a> {
    pub p: &'a Params,
    pub grid: &'a Grid,
    pub cell_begin: &'a [u32],
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub ghost: &'a [Vec3],
}

/// DualSPHysics 5.4's no-penetration correction (`ComputeNoPenVel`), into `out[i]` for
/// the fluid particle `first + i` with sort key `key[i]`. For each first-layer wall
/// particle b within REACH dp that the particle closes on (closer than CLOSING |N_b|
/// along n_b = N_b / |N_b|), and each axis k with |n_k| > AXIS dp on which it moves
/// towards the wall (v_ab,k n_k < 0):
///
/// delta_k -= (3 - 4 max(|r_ab,k / n_k|, 0.25)) v_ab,k n_k^2,
///
/// averaged over the wall particles that gave axis k a term; an axis that got none
/// stays 0, which the update reads as "not corrected". DualSPHysics writes the ratio
/// in metres against a unit normal (it is not scale-free) and AXIS as a fraction of dp;
/// both are kept as it has them. For dp up
/// to 0.1 m, |r_ab,k| < REACH dp keeps the ratio at 0.25 on every axis with |n_k| >=
/// 0.58 (a face's, an edge's, a corner's), so the factor is 2: the velocity towards
/// the wall is reflected. It also asks r_ab,k n_k < 0.75 m, which |r_ab| < REACH dp
/// makes true for any dp under 0.6 m; that test is left out.
pub fn deflect(w: &Walls, key: &[u32], first: usize, out: &mut [Vec3]) {
    out.par_iter_mut()
        .zip(key.par_iter())
        .enumerate()
        .for_each(|(i, (d, &k))| *d = deflection(w, first + i, k));
}

fn deflection(w: &Walls, a: usize, key: u32) -> Vec3 {
    let dp = w.p.dp;
    let reach2 = (REACH * dp) * (REACH * dp);
    let (pa, va) = (w.pos[a], w.vel[a]);
    let mut count = Vec3::ZERO;
    let mut sum = Vec3::ZERO;
    // Boundary rows only (keys 0..ncells).
    for (start, end) in rows(w.grid, w.cell_begin, cell_of(w.grid, key), 0) {
        for (b, dr, _) in hits(w.pos, start, end, pa, reach2) {
            let offset = w.ghost[b];
            let norm = offset.length();
            // A wall particle without a ghost (a dynamic one) has no normal.
            if !(norm > 0.0 && norm < FIRST_LAYER * dp) {
                continue;
            }
            let n = offset / norm;
            if n.dot(dr) >= CLOSING * norm {
                continue;
            }
            let dv = va - w.vel[b];
            for k in 0..3 {
                if n[k].abs() > AXIS * dp && dv[k] * n[k] < 0.0 {
                    let ratio = (dr[k] / n[k]).abs().max(0.25);
                    count[k] += 1.0;
                    sum[k] -= (3.0 - 4.0 * ratio) * dv[k] * n[k] * n[k];
                }
            }
        }
    }
    Vec3::select(count.cmpgt(Vec3::ZERO), sum / count, Vec3::ZERO)
}

/// The corrected state of one axis-wise update: on each axis with a correction,
/// v = v_from + delta and r = r_from + v dt (DualSPHysics' `ComputeVerletVarsFluid` and
/// `ComputeSymplecticCorr`: the axis's whole displacement, XSPH's included, is the
/// corrected velocity's); the others keep the update's `r` and `v`.
pub fn deflected(delta: Vec3, from: (Vec3, Vec3), dt: f32, r: Vec3, v: Vec3) -> (Vec3, Vec3) {
    let (r_from, v_from) = from;
    let on = delta.cmpne(Vec3::ZERO);
    let v_new = v_from + delta;
    (
        Vec3::select(on, r_from + v_new * dt, r),
        Vec3::select(on, v_new, v),
    )
}
