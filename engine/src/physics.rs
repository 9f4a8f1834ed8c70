//! The formulas of PHYSICS.md that more than one system uses, written once.
//!
//! The GPU twins include `shaders/common/*.wgsl`, which mirror these line for line; the
//! parity tests bound the difference.

use crate::params::Params;
use crate::real::Real;

/// q = r / h as the pair loops compute it: one multiplication by 1/h, hoisted out of
/// the loop. (`kernel` divides, as the filter and the gauges always have; the two differ
/// by a rounding, so each caller keeps its own and its results stay bit-identical.)
#[inline(always)]
pub fn q_of<R: Real>(r2: R, inv_h: f32) -> R {
    r2.sqrt() * r2.splat(inv_h)
}

/// Wendland C2 kernel W(q) for q = r/h < 2 (the caller has tested r < 2h). It is also
/// the XSPH weight.
#[inline(always)]
pub fn wendland<R: Real>(p: &Params, q: R) -> R {
    let t = q.splat(1.0) - q.splat(0.5) * q;
    let t2 = t * t;
    q.splat(p.kernel_w) * t2 * t2 * (q.splat(2.0) * q + q.splat(1.0))
}

/// F(q) with grad_a W_ab = r_ab F, for q = r/h < 2: the 1/r is folded in, so r -> 0 is
/// well defined.
#[inline(always)]
pub fn gradient_factor<R: Real>(p: &Params, q: R) -> R {
    let t = q.splat(1.0) - q.splat(0.5) * q;
    q.splat(p.kernel_f) * t * t * t
}

/// Wendland C2 kernel W(r, h) from r^2 (0 beyond 2h).
#[inline(always)]
pub fn kernel(p: &Params, r2: f32) -> f32 {
    let q = r2.sqrt() / p.h;
    if q >= 2.0 {
        return 0.0;
    }
    wendland(p, q)
}

/// F(r) from r^2 (0 beyond 2h): `gradient_factor` with its reach tested.
#[inline(always)]
pub fn kernel_gradient_factor(p: &Params, r2: f32) -> f32 {
    let q = r2.sqrt() / p.h;
    if q >= 2.0 {
        return 0.0;
    }
    gradient_factor(p, q)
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
pub fn sound_speed<R: Real>(p: &Params, rho: R) -> R {
    // A product, not a division: this runs once per pair.
    let x = rho * rho.splat(p.inv_rho0);
    rho.splat(p.c0) * x * x * x
}

/// Artificial viscosity Pi_ab (eq. 4) of a pair approaching (`dvr` = v_ab . r_ab < 0),
/// with `dvr_r2` = v_ab . r_ab / (r^2 + eta^2) and `inv_rab` = 1 / (rho_a + rho_b):
/// `-alpha h (c_a + c_b) dvr_r2 / (rho_a + rho_b)`, the mean sound speed and density's
/// factors 1/2 and 2 cancelling; 0 for a pair moving apart.
#[inline(always)]
pub fn viscosity_pi<R: Real>(p: &Params, dvr: R, dvr_r2: R, c_a: R, c_b: R, inv_rab: R) -> R {
    let visc_k = dvr.splat(-p.alpha * p.h);
    dvr.negative_or_zero(visc_k * (c_a + c_b) * dvr_r2 * inv_rab)
}

/// The density difference that drives density diffusion for a pair (PHYSICS.md,
/// "Density diffusion"): `rho_a - rho_b`, less with `hydrostatic` (Fourtakas et al. 2019)
/// the difference hydrostatic pressure alone would make over the pair's height
/// `dz = z_a - z_b`, `rho0 ((1 + x)^(1/gamma) - 1)` with `x = rho0 |g| dz / B`
/// (`p.ddt_hydro` is `rho0 |g| / B`).
#[inline(always)]
pub fn diffusion_psi<R: Real>(p: &Params, rho_a: R, rho_b: R, dz: R, hydrostatic: bool) -> R {
    let psi = rho_a - rho_b;
    if !hydrostatic {
        return psi;
    }
    let x = dz.splat(p.ddt_hydro) * dz;
    let rise = if x.within(ROOT_SERIES_REACH) {
        root_series(x)
    } else {
        root_less_one(x)
    };
    psi + dz.splat(p.rho0) * rise
}

/// Where `root_series` stands in for the root: its first term left out, 0.0141 x^7, is
/// 1e-11 here, under 2e-9 of the value, well inside f32's rounding. A pair's x is
/// `gamma |g| dz / c0^2` with |dz| < 2h, about 2e-3 for SPHERIC Test 2 at dp 0.02 and
/// under 0.02 for any scene whose c0 keeps to ten times its flow's speed.
pub const ROOT_SERIES_REACH: f32 = 0.05;

/// `(1 + x)^(1/7) - 1` by its binomial series to x^6, for |x| <= `ROOT_SERIES_REACH`.
/// Six multiplications and six additions where the root costs the vector loop four
/// divisions (three Newton steps and the quotient of `root_less_one`): a sweep with the
/// hydrostatic correction took 111 ms against 84 ms without it (`spheric_test2_modern`,
/// dp 0.02, 2 threads, AVX2), and the series with `diffusion_pair`'s single division
/// took the modern scene's `interact` from 223-254 to 173-181 ms a step.
#[inline(always)]
pub fn root_series<R: Real>(x: R) -> R {
    debug_assert_eq!(crate::params::GAMMA, 7.0);
    let c = |k: usize| x.splat(ROOT_SERIES[k]);
    x * (c(0) + x * (c(1) + x * (c(2) + x * (c(3) + x * (c(4) + x * c(5))))))
}

/// The series' coefficients, binom(1/7, k) for k = 1..6, highest power last.
pub const ROOT_SERIES: [f32; 6] = [
    1.0 / 7.0,
    -0.061_224_49,
    0.037_900_875,
    -0.027_072_053,
    0.020_884_155,
    -0.016_906_22,
];

/// `(1 + x)^(1/7) - 1` for any x > -1, written `x / (1 + y + ... + y^6)` with
/// `y = (1 + x)^(1/7)` (since `y^7 - 1 = x`): the same value without the cancellation of
/// `y - 1`, where x ~ 1e-3 would keep three significant digits in f32 and the GPU's
/// `pow` fewer still.
#[inline(always)]
pub fn root_less_one<R: Real>(x: R) -> R {
    let one = x.splat(1.0);
    let y = (one + x).root_gamma();
    let y2 = y * y;
    let y3 = y2 * y;
    let sum = one + y + y2 + y3 + y3 * (y + y2 + y3);
    x / sum
}

/// One pair's share of the diffusion sum, `psi (r_ab . grad_a W_ab) / (r^2 + eta^2) m_b /
/// rho_b`; D_a is `p.ddt_coef` (2 delta h c0) times the sum over the pairs the variant
/// takes.
#[inline(always)]
pub fn diffusion_pair<R: Real>(p: &Params, psi: R, r_dot_grad: R, r2: R, rho_b: R) -> R {
    // One division, not two: the vector loop's divisions are its slowest operations.
    psi * r_dot_grad * r2.splat(p.mass) / ((r2 + r2.splat(p.eta2)) * rho_b)
}

/// The density at which the EOS gives pressure `press` (hydrostatic initialisation).
pub fn density_for_pressure(p: &Params, press: f32) -> f32 {
    p.rho0 * (1.0 + press / p.tait_b).powf(1.0 / crate::params::GAMMA)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamsInput;

    fn params(dim: u32, dp: f32, coef_h: f32) -> Params {
        Params::new(ParamsInput {
            dim,
            dp,
            h: coef_h * (dim as f32 * dp * dp).sqrt(),
            rho0: 1000.0,
            c0: 30.0,
            alpha: 0.01,
            cfl: 0.2,
            xsph_eps: 0.5,
            rho_min: 700.0,
            rho_max: 1300.0,
            dt_min: 0.0,
            gravity: [0.0, 0.0, -9.81],
            domain_min: [0.0; 3],
            domain_max: [1.0; 3],
        })
    }

    /// Lattice offsets (in units of dp) within reach of the origin.
    fn lattice(dim: u32, n: i32) -> Vec<[f32; 3]> {
        let mut out = Vec::new();
        let kr = if dim == 3 { -n..=n } else { 0..=0 };
        for k in kr {
            for j in -n..=n {
                for i in -n..=n {
                    out.push([i as f32, j as f32, k as f32]);
                }
            }
        }
        out
    }

    #[test]
    fn kernel_sums_to_one_on_a_lattice() {
        for dim in [2, 3] {
            for coef_h in [1.0, 1.3] {
                let dp = 0.01;
                let p = params(dim, dp, coef_h);
                let volume = dp.powi(dim as i32);
                let sum: f64 = lattice(dim, 6)
                    .iter()
                    .map(|o| {
                        let r2 = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]) * dp * dp;
                        (volume * kernel(&p, r2)) as f64
                    })
                    .sum();
                assert!(
                    (sum - 1.0).abs() < 0.01,
                    "{dim}D, coef_h {coef_h}: sum V W = {sum}"
                );
            }
        }
    }

    #[test]
    fn kernel_gradient_is_antisymmetric_and_sums_to_zero() {
        for dim in [2, 3] {
            let dp = 0.01;
            let p = params(dim, dp, 1.0);
            let volume = dp.powi(dim as i32);
            let mut sum = [0.0f64; 3];
            let a = [0.3f32, 0.2, 0.1];
            for o in lattice(dim, 6) {
                let b = [a[0] + o[0] * dp, a[1] + o[1] * dp, a[2] + o[2] * dp];
                let r_ab = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
                let r_ba = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let r2 = r_ab.iter().map(|x| x * x).sum::<f32>();
                let f = kernel_gradient_factor(&p, r2);
                for i in 0..3 {
                    // grad_a W_ab = -grad_b W_ba, exactly.
                    assert_eq!(r_ab[i] * f, -(r_ba[i] * f));
                    sum[i] += (volume * r_ab[i] * f) as f64;
                }
            }
            for s in sum {
                assert!(
                    s.abs() * p.h as f64 <= 1e-5,
                    "{dim}D: sum V grad W = {sum:?}"
                );
            }
        }
    }

    #[test]
    fn kernel_gradient_is_the_derivative_of_the_kernel() {
        let p = params(3, 0.01, 1.0);
        for i in 1..40 {
            let r = 2.0 * p.h * i as f32 / 40.0;
            let e = 1e-4 * p.h;
            let dw = (kernel(&p, (r + e) * (r + e)) - kernel(&p, (r - e) * (r - e))) / (2.0 * e);
            let analytic = r * kernel_gradient_factor(&p, r * r);
            let scale = p.kernel_w / p.h;
            assert!(
                (dw - analytic).abs() < 2e-3 * scale,
                "r = {r}: dW/dr = {dw}, r F(r) = {analytic}"
            );
        }
        assert_eq!(kernel(&p, 4.0 * p.h * p.h), 0.0);
        assert_eq!(kernel_gradient_factor(&p, 4.0 * p.h * p.h), 0.0);
    }

    #[test]
    fn diffusion_relaxes_a_denser_particle_toward_its_neighbour() {
        let p = params(2, 0.01, 1.0).with_density_diffusion(0.1, false);
        let dr = [0.008f32, 0.004, 0.0];
        let r2 = dr.iter().map(|x| x * x).sum::<f32>();
        // r_ab . grad_a W_ab = r^2 F(r) <= 0.
        let r_dot_grad = r2 * kernel_gradient_factor(&p, r2);
        assert!(r_dot_grad < 0.0);
        let (dense, light) = (1002.0, 1000.0);
        let psi = diffusion_psi(&p, dense, light, dr[1], false);
        assert_eq!(psi, 2.0);
        let d_dense = p.ddt_coef * diffusion_pair(&p, psi, r_dot_grad, r2, light);
        let psi = diffusion_psi(&p, light, dense, -dr[1], false);
        let d_light = p.ddt_coef * diffusion_pair(&p, psi, r_dot_grad, r2, dense);
        assert!(d_dense < 0.0 && d_light > 0.0, "{d_dense}, {d_light}");
        // Equal densities: nothing to diffuse.
        let psi = diffusion_psi(&p, light, light, dr[1], false);
        assert_eq!(diffusion_pair(&p, psi, r_dot_grad, r2, light), 0.0);
    }

    #[test]
    fn hydrostatic_correction_cancels_the_hydrostatic_density_difference() {
        // 2D: gravity down y, and the diffusion's vertical axis is y.
        let mut p = params(2, 0.01, 1.0);
        p.gravity = [0.0, -9.81, 0.0, 0.0];
        let p = p.with_density_diffusion(0.1, true);
        assert!((p.ddt_hydro - p.rho0 * 9.81 / p.tait_b).abs() <= 1e-6 * p.ddt_hydro);
        for dz in [0.005f32, 0.01, 0.02] {
            // a at the free surface (rho0), b dz below it at the hydrostatic density of
            // rho0 |g| dz: the pair's whole difference is hydrostatic.
            let rho_b = density_for_pressure(&p, p.rho0 * 9.81 * dz);
            let raw = diffusion_psi(&p, p.rho0, rho_b, dz, false);
            let psi = diffusion_psi(&p, p.rho0, rho_b, dz, true);
            assert!(raw < -1e-3, "dz = {dz}: raw difference {raw}");
            // Left: the rounding of two densities near 1000 (an f32 ulp there is 6e-5).
            assert!(psi.abs() <= 2.5e-4, "dz = {dz}: psi {psi} (raw {raw})");
            // Seen from b (the lower particle), the same pair cancels to first order:
            // the EOS is not linear, so the two sides differ by O(x^2).
            let psi_b = diffusion_psi(&p, rho_b, p.rho0, -dz, true);
            assert!(psi_b.abs() <= 1e-2 * raw.abs(), "dz = {dz}: psi_b {psi_b}");
        }
        // Not a hydrostatic pair (b denser than its depth gives): the excess remains.
        let rho_b = density_for_pressure(&p, p.rho0 * 9.81 * 0.01) + 1.0;
        let psi = diffusion_psi(&p, p.rho0, rho_b, 0.01, true);
        assert!((psi + 1.0).abs() < 1e-3, "psi {psi}");
    }

    /// The series is the binomial one of (1 + x)^(1/7) (its coefficients from the
    /// recurrence, in f64), and both ways of the root agree with f64's to f32's rounding
    /// over the series' reach, at its edge, and beyond it.
    #[test]
    fn the_hydrostatic_root_matches_f64_both_ways() {
        let mut c = 1.0f64;
        let mut series = Vec::new();
        for k in 1..=6 {
            c *= (1.0 / 7.0 - (k - 1) as f64) / k as f64;
            series.push(c);
        }
        let x = 0.5f32;
        let by_terms: f64 = series
            .iter()
            .enumerate()
            .map(|(k, c)| c * (x as f64).powi(k as i32 + 1))
            .sum();
        assert!((root_series(x) as f64 - by_terms).abs() <= 1e-7 * by_terms.abs());
        let exact = |x: f32| (1.0 + x as f64).powf(1.0 / 7.0) - 1.0;
        let reach = ROOT_SERIES_REACH;
        for i in -100..=100 {
            let x = reach * i as f32 / 100.0;
            let want = exact(x);
            for (how, got) in [("series", root_series(x)), ("root", root_less_one(x))] {
                let err = (got as f64 - want).abs();
                assert!(
                    err <= 4e-7 * want.abs(),
                    "{how} at x = {x}: {got} against {want}"
                );
            }
        }
        for x in [0.06f32, -0.2, 0.9] {
            let err = (root_less_one(x) as f64 - exact(x)).abs();
            assert!(err <= 4e-7 * exact(x).abs(), "root at {x}");
        }
        // Past the reach the series' error grows as x^7: the switch is needed.
        assert!((root_series(0.9) as f64 - exact(0.9)).abs() > 1e-3 * exact(0.9));
    }

    #[test]
    fn equation_of_state_inverts_and_gives_c0_at_rest() {
        let p = params(3, 0.01, 1.0);
        assert_eq!(pressure(&p, p.rho0), 0.0);
        assert!((sound_speed(&p, p.rho0) - p.c0).abs() < 1e-5);
        for press in [0.0f32, 100.0, 5000.0, 50_000.0] {
            let rho = density_for_pressure(&p, press);
            let back = pressure(&p, rho);
            assert!(
                (back - press).abs() <= 1e-3 * press.max(100.0),
                "{press} -> {rho} -> {back}"
            );
        }
        // B = c0^2 rho0 / gamma: dP/drho at rho0 is c0^2.
        let e = 0.01;
        let slope = (pressure(&p, p.rho0 + e) - pressure(&p, p.rho0 - e)) / (2.0 * e);
        assert!(
            (slope / (p.c0 * p.c0) - 1.0).abs() < 1e-2,
            "dP/drho = {slope}"
        );
    }
}
