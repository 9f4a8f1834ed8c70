use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::Params;
use sluice_engine::physics::pressure;

use crate::deflect::deflected;

/// r^{n+1} = r^n + dt V^n + dt^2/2 F^n (Verlet and Euler steps alike), V the velocity
/// the particle moves with (`vel`s, the first, XSPH's or v^n itself); on the axes
/// `deflection` (empty without the correction) corrects, r^n + dt (v^n + delta).
pub fn advance_positions(
    dt: f32,
    pos: &mut [Vec3],
    (move_vel, vel): (&[Vec3], &[Vec3]),
    acc: &[Vec3],
    deflection: &[Vec3],
) {
    let half_dt2 = 0.5 * dt * dt;
    pos.par_iter_mut()
        .zip(move_vel.par_iter().zip(acc.par_iter()))
        .enumerate()
        .for_each(|(i, (r, (&v, &f)))| {
            let moved = *r + (v * dt + f * half_dt2);
            *r = match deflection.get(i) {
                Some(&delta) => deflected(delta, (*r, vel[i]), dt, moved, vel[i]).0,
                None => moved,
            };
        });
}

/// Verlet: v^{n+1} = v^{n-1} + 2 dt F^n; Euler: v^{n+1} = v^n + dt F^n; on the axes
/// `deflection` (empty without the correction) corrects, v^n + delta. Either way
/// `vel_prev` becomes v^n.
pub fn advance_velocities(
    dt: f32,
    euler: bool,
    vel: &mut [Vec3],
    vel_prev: &mut [Vec3],
    acc: &[Vec3],
    deflection: &[Vec3],
) {
    vel.par_iter_mut()
        .zip(vel_prev.par_iter_mut().zip(acc.par_iter()))
        .enumerate()
        .for_each(|(i, (v, (vp, &f)))| {
            let mut next = if euler {
                *v + f * dt
            } else {
                *vp + f * (2.0 * dt)
            };
            if let Some(&delta) = deflection.get(i) {
                next = deflected(delta, (Vec3::ZERO, *v), dt, Vec3::ZERO, next).1;
            }
            *vp = *v;
            *v = next;
        });
}

/// The density columns of a range of particles.
pub struct Columns<'a> {
    pub rho: &'a mut [f32],
    pub rho_prev: &'a mut [f32],
    pub press: &'a mut [f32],
    pub drho: &'a [f32],
}

/// The density chain, as the velocity one, and the EOS. `floor` keeps boundary
/// particles at or above rho0 (PHYSICS.md, DBC).
pub fn advance_densities(p: &Params, dt: f32, euler: bool, floor: Option<f32>, c: Columns) {
    let floor = floor.unwrap_or(f32::NEG_INFINITY);
    c.rho
        .par_iter_mut()
        .zip(c.rho_prev.par_iter_mut())
        .zip(c.press.par_iter_mut().zip(c.drho.par_iter()))
        .for_each(|((r, rp), (pr, &d))| {
            let next = if euler {
                *r + d * dt
            } else {
                *rp + d * (2.0 * dt)
            };
            *rp = *r;
            // Not `max`: it would turn a NaN into the floor and hide it.
            *r = if next < floor { floor } else { next };
            *pr = pressure(p, *r);
        });
}
