use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::Params;

/// The largest |dv/dt| and |v| over fluid particles and |v.r|/(r^2+eta^2) over pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Maxima {
    pub acc: f32,
    pub vel: f32,
    pub visc: f32,
}

impl Maxima {
    pub fn is_finite(&self) -> bool {
        self.acc.is_finite() && self.vel.is_finite() && self.visc.is_finite()
    }
}

/// `f32::max` drops NaN; this keeps it, so a NaN anywhere reaches the caller.
fn max_nan(a: f32, b: f32) -> f32 {
    if a.is_nan() || b.is_nan() {
        f32::NAN
    } else {
        a.max(b)
    }
}

fn max_len2(v: &[Vec3]) -> f32 {
    v.par_iter()
        .map(|x| x.length_squared())
        .reduce(|| 0.0, max_nan)
}

pub fn maxima(acc: &[Vec3], vel: &[Vec3], visc: &[f32]) -> Maxima {
    Maxima {
        acc: max_len2(acc).sqrt(),
        vel: max_len2(vel).sqrt(),
        visc: visc.par_iter().copied().reduce(|| 0.0, max_nan),
    }
}

/// dt = CFL min(dt_f, dt_cv) (PHYSICS.md, "Variable time step").
pub fn time_step(p: &Params, m: &Maxima) -> f32 {
    let dt_f = (p.h / m.acc).sqrt();
    let dt_cv = p.h / (p.c0.max(10.0 * m.vel) + p.h * m.visc);
    p.cfl * dt_f.min(dt_cv)
}
