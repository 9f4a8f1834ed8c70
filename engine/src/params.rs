//! The physics parameters every system reads, CPU and GPU alike.
//!
//! `#[repr(C)]` and `Pod` so the struct goes to a uniform buffer as it is; every member is
//! a 4-byte scalar or a 16-byte vector, so the layout is also WGSL's. Everything derived
//! (B, alpha_D, the gradient factor, eta^2) is computed once here, never in a kernel.

use bytemuck::{Pod, Zeroable};

/// gamma of the Tait equation (PHYSICS.md, eq. 4). A constant, not a scene input: with
/// gamma = 7 the EOS is x^7 and the sound speed x^3, which the hot loops exploit.
pub const GAMMA: f32 = 7.0;

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Params {
    /// Gravity (xyz; w unused). In 2D the vertical axis is y and z is 0.
    pub gravity: [f32; 4],
    pub domain_min: [f32; 4],
    pub domain_max: [f32; 4],
    /// Smoothing length h.
    pub h: f32,
    /// Particle mass m = rho0 dp^dim (fluid and boundary alike).
    pub mass: f32,
    pub rho0: f32,
    /// 1 / rho0.
    pub inv_rho0: f32,
    /// Tait B = c0^2 rho0 / gamma.
    pub tait_b: f32,
    /// Reference speed of sound c0.
    pub c0: f32,
    /// Artificial viscosity alpha.
    pub alpha: f32,
    /// eta^2 = 0.01 h^2.
    pub eta2: f32,
    /// Kernel normalisation alpha_D.
    pub kernel_w: f32,
    /// -5 alpha_D / h^2: grad W = r_ab * kernel_f * (1 - q/2)^3.
    pub kernel_f: f32,
    pub cfl: f32,
    /// XSPH epsilon (0 when XSPH is off).
    pub xsph_eps: f32,
    pub rho_min: f32,
    pub rho_max: f32,
    /// Lower bound on dt (0: none).
    pub dt_min: f32,
    pub dp: f32,
    pub dim: u32,
    /// Density diffusion's coefficient 2 delta h c0 (0 when the scene has none).
    pub ddt_coef: f32,
    /// Fourtakas' hydrostatic factor rho0 |g| / B (0 when the scene has no diffusion or
    /// takes Molteni-Colagrossi's, which has no hydrostatic part).
    pub ddt_hydro: f32,
    // A scalar, not an array: a uniform's arrays need a 16-byte stride.
    pub _pad2: u32,
}

/// What `Params::new` needs; the scene builder fills it.
#[derive(Clone, Copy, Debug)]
pub struct ParamsInput {
    pub dim: u32,
    pub dp: f32,
    pub h: f32,
    pub rho0: f32,
    pub c0: f32,
    pub alpha: f32,
    pub cfl: f32,
    pub xsph_eps: f32,
    pub rho_min: f32,
    pub rho_max: f32,
    pub dt_min: f32,
    pub gravity: [f32; 3],
    pub domain_min: [f32; 3],
    pub domain_max: [f32; 3],
}

impl Params {
    pub fn new(i: ParamsInput) -> Params {
        let h = i.h;
        let kernel_w = if i.dim == 2 {
            7.0 / (4.0 * std::f32::consts::PI * h * h)
        } else {
            21.0 / (16.0 * std::f32::consts::PI * h * h * h)
        };
        let v4 = |v: [f32; 3]| [v[0], v[1], v[2], 0.0];
        Params {
            gravity: v4(i.gravity),
            domain_min: v4(i.domain_min),
            domain_max: v4(i.domain_max),
            h,
            mass: i.rho0 * i.dp.powi(i.dim as i32),
            rho0: i.rho0,
            inv_rho0: 1.0 / i.rho0,
            tait_b: i.c0 * i.c0 * i.rho0 / GAMMA,
            c0: i.c0,
            alpha: i.alpha,
            eta2: 0.01 * h * h,
            kernel_w,
            kernel_f: -5.0 * kernel_w / (h * h),
            cfl: i.cfl,
            xsph_eps: i.xsph_eps,
            rho_min: i.rho_min,
            rho_max: i.rho_max,
            dt_min: i.dt_min,
            dp: i.dp,
            dim: i.dim,
            ddt_coef: 0.0,
            ddt_hydro: 0.0,
            _pad2: 0,
        }
    }

    /// These parameters with density diffusion's constants filled: `delta`, and whether
    /// the Fourtakas hydrostatic correction applies (with |g| the magnitude of gravity).
    pub fn with_density_diffusion(mut self, delta: f32, hydrostatic: bool) -> Params {
        self.ddt_coef = 2.0 * delta * self.h * self.c0;
        if hydrostatic {
            let g = self.gravity;
            let g_abs = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
            self.ddt_hydro = self.rho0 * g_abs / self.tait_b;
        }
        self
    }

    /// Interaction radius 2h.
    pub fn support(&self) -> f32 {
        2.0 * self.h
    }
}
