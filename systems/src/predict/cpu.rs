use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::Params;
use sluice_engine::physics::pressure;

/// The state at n (saved) and the fluid columns the predictor moves to n+1/2.
pub struct Fluid<'a> {
    pub pos: &'a mut [Vec3],
    pub vel: &'a mut [Vec3],
    pub pos_prev: &'a mut [Vec3],
    pub vel_prev: &'a mut [Vec3],
    pub acc: &'a [Vec3],
}

/// r^{n+1/2} = r^n + dt/2 v^n, v^{n+1/2} = v^n + dt/2 F^n, saving r^n and v^n.
pub fn predict_motion(dt: f32, f: Fluid) {
    let half = 0.5 * dt;
    f.pos
        .par_iter_mut()
        .zip(f.vel.par_iter_mut())
        .zip(f.pos_prev.par_iter_mut().zip(f.vel_prev.par_iter_mut()))
        .zip(f.acc.par_iter())
        .for_each(|(((r, v), (rp, vp)), &a)| {
            *rp = *r;
            *vp = *v;
            *r += *v * half;
            *v += a * half;
        });
}

/// The density columns of a range of particles.
pub struct Densities<'a> {
    pub rho: &'a mut [f32],
    pub rho_prev: &'a mut [f32],
    pub press: &'a mut [f32],
    pub drho: &'a [f32],
}

/// rho^{n+1/2} = rho^n + dt/2 D^n, saving rho^n, and the EOS; `floor` keeps boundary
/// particles at or above rho0 (PHYSICS.md, DBC).
pub fn predict_densities(p: &Params, dt: f32, floor: Option<f32>, c: Densities) {
    let floor = floor.unwrap_or(f32::NEG_INFINITY);
    let half = 0.5 * dt;
    c.rho
        .par_iter_mut()
        .zip(c.rho_prev.par_iter_mut())
        .zip(c.press.par_iter_mut().zip(c.drho.par_iter()))
        .for_each(|((r, rp), (pr, &d))| {
            *rp = *r;
            let next = *r + d * half;
            // Not `max`: it would turn a NaN into the floor and hide it.
            *r = if next < floor { floor } else { next };
            *pr = pressure(p, *r);
        });
}
