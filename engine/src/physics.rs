//! The formulas of PHYSICS.md that more than one system uses, written once.
//!
//! The GPU twins include `shaders/common/*.wgsl`, which mirror these line for line; the
//! parity tests bound the difference.

use crate::params::Params;

/// Wendland C2 kernel W(r, h) from r^2 (0 beyond 2h).
#[inline(always)]
pub fn kernel(p: &Params, r2: f32) -> f32 {
    let q = r2.sqrt() / p.h;
    if q >= 2.0 {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    let t2 = t * t;
    p.kernel_w * t2 * t2 * (2.0 * q + 1.0)
}

/// F(r) with grad_a W_ab = r_ab F(r): the 1/r is folded in, so r -> 0 is well defined.
#[inline(always)]
pub fn kernel_gradient_factor(p: &Params, r2: f32) -> f32 {
    let q = r2.sqrt() / p.h;
    if q >= 2.0 {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    p.kernel_f * t * t * t
}

/// Tait equation of state, gamma = 7.
#[inline(always)]
pub fn pressure(p: &Params, rho: f32) -> f32 {
    let x = rho / p.rho0;
    let x2 = x * x;
    let x3 = x2 * x;
    p.tait_b * (x3 * x3 * x - 1.0)
}

/// Speed of sound c0 (rho/rho0)^((gamma-1)/2), gamma = 7.
#[inline(always)]
pub fn sound_speed(p: &Params, rho: f32) -> f32 {
    // A product, not a division: this runs once per pair.
    let x = rho * p.inv_rho0;
    p.c0 * x * x * x
}

/// The density at which the EOS gives pressure `press` (hydrostatic initialisation).
pub fn density_for_pressure(p: &Params, press: f32) -> f32 {
    p.rho0 * (1.0 + press / p.tait_b).powf(1.0 / crate::params::GAMMA)
}
