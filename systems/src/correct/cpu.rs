use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::Params;
use sluice_engine::physics::pressure;

use crate::deflect::deflected;

/// The fluid columns the corrector reads (state n, the half step) and writes.
pub struct Fluid<'a> {
    pub pos: &'a mut [Vec3],
    pub vel: &'a mut [Vec3],
    pub pos_prev: &'a [Vec3],
    pub vel_prev: &'a [Vec3],
    pub acc: &'a [Vec3],
    /// The XSPH velocity at the half step (empty without XSPH).
    pub vel_move: &'a [Vec3],
    /// `deflect`'s no-penetration correction (empty without it).
    pub deflection: &'a [Vec3],
}

/// v^{n+1} = v^n + dt F^{n+1/2}, r^{n+1} = r^n + dt (v^{n+1} + v^n) / 2. With XSPH the
/// displacement gains dt (v_xsph - v)^{n+1/2}, the XSPH correction of the half step's
/// velocity: DualSPHysics 5.4 has no XSPH, but it adds its position corrections
/// (shifting) to the corrector's displacement only, never the predictor's, and so
/// does this. On the axes `deflection` corrects, v^{n+1} = v^n + delta and r^{n+1} =
/// r^n + dt v^{n+1}, XSPH's term left out (`deflected`).
pub fn correct_motion(dt: f32, f: Fluid) {
    let half = 0.5 * dt;
    let xsph = !f.vel_move.is_empty();
    f.pos
        .par_iter_mut()
        .zip(f.vel.par_iter_mut())
        .zip(f.pos_prev.par_iter().zip(f.vel_prev.par_iter()))
        .zip(f.acc.par_iter())
        .enumerate()
        .for_each(|(i, (((r, v), (&rp, &vp)), &a))| {
            let next = vp + a * dt;
            let mut moved = rp + (vp + next) * half;
            if xsph {
                moved += (f.vel_move[i] - *v) * dt;
            }
            (*r, *v) = match f.deflection.get(i) {
                Some(&delta) => deflected(delta, (rp, vp), dt, moved, next),
                None => (moved, next),
            };
        });
}

/// The density columns of a range of particles.
pub struct Densities<'a> {
    pub rho: &'a mut [f32],
    pub rho_prev: &'a [f32],
    pub press: &'a mut [f32],
    pub drho: &'a [f32],
}

/// eps = -(D^{n+1/2} / rho^{n+1/2}) dt, rho^{n+1} = rho^n (2 - eps) / (2 + eps), and the
/// EOS; `floor` keeps boundary particles at or above rho0 (PHYSICS.md, DBC).
pub fn correct_densities(p: &Params, dt: f32, floor: Option<f32>, c: Densities) {
    let floor = floor.unwrap_or(f32::NEG_INFINITY);
    c.rho
        .par_iter_mut()
        .zip(c.rho_prev.par_iter())
        .zip(c.press.par_iter_mut().zip(c.drho.par_iter()))
        .for_each(|((r, &rp), (pr, &d))| {
            let eps = -(d / *r) * dt;
            let next = rp * (2.0 - eps) / (2.0 + eps);
            // Not `max`: it would turn a NaN into the floor and hide it.
            *r = if next < floor { floor } else { next };
            *pr = pressure(p, *r);
        });
}
