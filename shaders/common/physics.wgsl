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

// Artificial viscosity Pi_ab of a pair (0 moving apart): `viscosity_pi` of
// `engine/src/physics.rs`.
fn viscosity_pi(p: Params, dvr: f32, dvr_r2: f32, c_a: f32, c_b: f32, inv_rab: f32) -> f32 {
    if (dvr < 0.0) {
        let visc_k = -p.alpha * p.h;
        return visc_k * (c_a + c_b) * dvr_r2 * inv_rab;
    }
    return 0.0;
}

// Where the series of `(1 + x)^(1/7) - 1` stands in for the root, and its coefficients:
// `ROOT_SERIES_REACH` and `ROOT_SERIES` of `engine/src/physics.rs`.
const ROOT_SERIES_REACH: f32 = 0.05;
const ROOT_SERIES: array<f32, 6> = array<f32, 6>(
    0.14285715, -0.06122449, 0.037900875, -0.027072053, 0.020884155, -0.01690622
);

// Density diffusion's density difference of a pair, `rho_a - rho_b`, less with
// `hydrostatic` the hydrostatic part over `dz = z_a - z_b` (Fourtakas et al. 2019), the
// root by its series where x is small and written without cancellation elsewhere:
// `diffusion_psi` of `engine/src/physics.rs`.
fn diffusion_psi(p: Params, rho_a: f32, rho_b: f32, dz: f32, hydrostatic: bool) -> f32 {
    let psi = rho_a - rho_b;
    if (!hydrostatic) {
        return psi;
    }
    let x = p.ddt_hydro * dz;
    if (abs(x) <= ROOT_SERIES_REACH) {
        let c = ROOT_SERIES;
        let series = x * (c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5])))));
        return psi + p.rho0 * series;
    }
    let y = pow(1.0 + x, 1.0 / 7.0);
    let y2 = y * y;
    let y3 = y2 * y;
    let sum = 1.0 + y + y2 + y3 + y3 * (y + y2 + y3);
    return psi + p.rho0 * (x / sum);
}

// One pair's share of the diffusion sum (times `p.ddt_coef` for D_a).
fn diffusion_pair(p: Params, psi: f32, r_dot_grad: f32, r2: f32, rho_b: f32) -> f32 {
    return psi * r_dot_grad * p.mass / ((r2 + p.eta2) * rho_b);
}

// Tait equation of state, gamma = 7.
fn pressure(p: Params, rho: f32) -> f32 {
    let x = rho / p.rho0;
    let x2 = x * x;
    let x3 = x2 * x;
    return p.tait_b * (x3 * x3 * x - 1.0);
}

// The density the Tait equation gives a pressure: `density_for_pressure` in physics.rs.
fn density_for_pressure(p: Params, press: f32) -> f32 {
    return p.rho0 * pow(1.0 + press / p.tait_b, 1.0 / 7.0);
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
