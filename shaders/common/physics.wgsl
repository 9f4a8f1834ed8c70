// The formulas of PHYSICS.md that more than one shader uses: the twins of
// `engine/src/physics.rs`, line for line.
#include "common/params.wgsl"

// F(r) with grad_a W_ab = r_ab F(r), from r^2 (0 beyond 2h).
fn kernel_gradient_factor(p: Params, r2: f32) -> f32 {
    let q = sqrt(r2) / p.h;
    if (q >= 2.0) {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    return p.kernel_f * t * t * t;
}

// Wendland C2 kernel W(r, h) from r^2 (0 beyond 2h).
fn kernel(p: Params, r2: f32) -> f32 {
    let q = sqrt(r2) / p.h;
    if (q >= 2.0) {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    let t2 = t * t;
    return p.kernel_w * t2 * t2 * (2.0 * q + 1.0);
}

// Tait equation of state, gamma = 7.
fn pressure(p: Params, rho: f32) -> f32 {
    let x = rho / p.rho0;
    let x2 = x * x;
    let x3 = x2 * x;
    return p.tait_b * (x3 * x3 * x - 1.0);
}

// Speed of sound c0 (rho/rho0)^3.
fn sound_speed(p: Params, rho: f32) -> f32 {
    let x = rho * p.inv_rho0;
    return p.c0 * x * x * x;
}

// Not finite (NaN or infinite): the exponent bits all set. A comparison would not do:
// WGSL lets implementations assume that no value is NaN.
fn not_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) == 0x7f800000u;
}
