// The formulas of PHYSICS.md that more than one shader uses: the twins of
// `engine/src/physics.rs`, line for line.
#include "common/params.wgsl"

// Every kernel function takes q = |r_ab| / h as its caller computes it (the pair loops:
// sqrt(r2) * inv_h), so that a shader and its CPU twin round q alike.

// F(q) with grad_a W_ab = r_ab F (0 from q = 2).
fn kernel_gradient_factor(p: Params, q: f32) -> f32 {
    if (q >= 2.0) {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    return p.kernel_f * t * t * t;
}

// Wendland C2 kernel W(q) (0 from q = 2).
fn kernel_value(p: Params, q: f32) -> f32 {
    if (q >= 2.0) {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    let t2 = t * t;
    return p.kernel_w * t2 * t2 * (2.0 * q + 1.0);
}

// The XSPH weight of a pair, W(q) / (rho_a + rho_b) as `inv_rab`; the factor 2 of the
// mean density is in the sum's coefficient.
fn xsph_weight(p: Params, q: f32, inv_rab: f32) -> f32 {
    return kernel_value(p, q) * inv_rab;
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
