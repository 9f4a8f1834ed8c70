//! Turns a valid scene into particles, parameters, the grid and the scene objects.
//!
//! Particles sit on one global lattice of spacing dp (points i * dp), as DualSPHysics'
//! case generator places them. A lattice point belongs to at most one body: boundary
//! bodies take precedence over fluid, and earlier bodies over later ones.

use std::path::Path;

use glam::Vec3;

use super::model::{Body, Resolution, Scene};
use super::validate::{invalid, validate};
use crate::error::SceneError;
use crate::grid::Grid;
use crate::params::{Params, ParamsInput};
use crate::particles::{Kind, Particles};
use crate::physics;
use crate::state::{RunStats, SimState};

/// A fluid block of the scene (a hecs component).
#[derive(Clone, Debug, PartialEq)]
pub struct FluidBlock {
    pub body: usize,
    pub min: Vec3,
    pub max: Vec3,
    pub particles: usize,
}

/// A boundary body of the scene (a hecs component).
#[derive(Clone, Debug, PartialEq)]
pub struct BoundaryBody {
    pub body: usize,
    pub shape: &'static str,
    pub min: Vec3,
    pub max: Vec3,
    pub particles: usize,
}

/// A water-height probe (a hecs component): a vertical scan at `at` from `from` up.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightProbe {
    pub name: String,
    /// A point of the vertical line; its vertical coordinate is where the scan starts.
    pub at: Vec3,
}

/// A wall pressure sensor (a hecs component).
#[derive(Clone, Debug, PartialEq)]
pub struct PressureProbe {
    pub name: String,
    pub at: Vec3,
    /// The fluid-side point, off the wall along its normal.
    pub fluid_at: Vec3,
}

/// What a scene builds: the state a pipeline steps and the scene objects it came from.
pub struct Setup {
    pub state: SimState,
    pub world: hecs::World,
    /// Simulated seconds between gauge samples.
    pub gauge_interval: f64,
    pub shepard_every: Option<u32>,
    pub xsph: bool,
    pub h_swl: f32,
    pub fluid: usize,
    pub boundary: usize,
}

/// A body's box in lattice indices (inclusive). In 2D the third axis is 0..=0.
#[derive(Clone, Copy)]
struct Lattice {
    lo: [i64; 3],
    hi: [i64; 3],
}

impl Lattice {
    fn new(min: Vec3, max: Vec3, dp: f32, dim: usize) -> Lattice {
        let mut lo = [0; 3];
        let mut hi = [0; 3];
        for a in 0..dim {
            // The tolerance keeps a face that lies on a lattice plane from being lost to
            // rounding (0.3 / 0.01 is 29.999998 in f32).
            lo[a] = (min[a] as f64 / dp as f64 - 1e-4).ceil() as i64;
            hi[a] = (max[a] as f64 / dp as f64 + 1e-4).floor() as i64;
        }
        Lattice { lo, hi }
    }

    fn points(&self) -> u64 {
        (0..3)
            .map(|a| (self.hi[a] - self.lo[a] + 1).max(0) as u64)
            .product()
    }

    fn contains(&self, p: [i64; 3]) -> bool {
        (0..3).all(|a| p[a] >= self.lo[a] && p[a] <= self.hi[a])
    }

    fn strictly_inside(&self, p: [i64; 3], dim: usize) -> bool {
        (0..dim).all(|a| p[a] > self.lo[a] && p[a] < self.hi[a])
    }

    fn for_each(&self, mut f: impl FnMut([i64; 3])) {
        for k in self.lo[2]..=self.hi[2] {
            for j in self.lo[1]..=self.hi[1] {
                for i in self.lo[0]..=self.hi[0] {
                    f([i, j, k]);
                }
            }
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Shape {
    Fluid,
    Tank,
    Solid,
}

struct Placed {
    shape: Shape,
    /// The box the scene gives.
    lattice: Lattice,
    /// The box with the walls' extra layers (a tank's go outwards, a solid's inwards).
    outer: Lattice,
    layers: i64,
}

impl Placed {
    fn new(shape: Shape, lattice: Lattice, layers: u32, dim: usize) -> Placed {
        let layers = layers as i64;
        let mut outer = lattice;
        if shape == Shape::Tank {
            for a in 0..dim {
                outer.lo[a] -= layers - 1;
                if a + 1 < dim {
                    outer.hi[a] += layers - 1;
                }
            }
        }
        Placed {
            shape,
            lattice,
            outer,
            layers,
        }
    }

    /// Whether a lattice point is a boundary particle of this body.
    fn is_wall(&self, p: [i64; 3], dim: usize) -> bool {
        if !self.outer.contains(p) {
            return false;
        }
        let (l, n, up) = (&self.lattice, self.layers, dim - 1);
        match self.shape {
            Shape::Fluid => false,
            Shape::Tank => p[up] <= l.lo[up] || (0..up).any(|a| p[a] <= l.lo[a] || p[a] >= l.hi[a]),
            Shape::Solid => (0..dim).any(|a| p[a] < l.lo[a] + n || p[a] > l.hi[a] - n),
        }
    }
}

pub fn build(scene: &Scene, path: &Path) -> Result<Setup, SceneError> {
    validate(scene, path)?;
    let dim = scene.dimension as usize;
    let up = dim - 1;
    let v3 = |v: &[f32]| Vec3::new(v[0], v[1], if dim == 3 { v[2] } else { 0.0 });
    let phys = &scene.physics;

    let dp = match scene.resolution {
        Resolution::Dp(dp) => dp,
        Resolution::Particles(n) => {
            let volume: f64 = scene
                .bodies
                .iter()
                .filter(|b| matches!(b, Body::Fluid { .. }))
                .map(|b| {
                    let (min, max) = b.bounds();
                    (0..dim).map(|a| (max[a] - min[a]) as f64).product::<f64>()
                })
                .sum();
            let dp = (volume / n as f64).powf(1.0 / dim as f64) as f32;
            if dp.is_nan() || dp <= 0.0 {
                return Err(invalid(
                    path,
                    "resolution.Particles",
                    n,
                    "expected the fluid bodies to have a volume to fill",
                ));
            }
            dp
        }
    };

    let placed: Vec<Placed> = scene
        .bodies
        .iter()
        .map(|b| {
            let (min, max) = b.bounds();
            let shape = match b {
                Body::Fluid { .. } => Shape::Fluid,
                Body::Tank { .. } => Shape::Tank,
                Body::Solid { .. } => Shape::Solid,
            };
            Placed::new(
                shape,
                Lattice::new(v3(min), v3(max), dp, dim),
                b.layers(),
                dim,
            )
        })
        .collect();
    let domain_lattice = Lattice::new(v3(&scene.domain.min), v3(&scene.domain.max), dp, dim);
    if let Some(i) = placed
        .iter()
        .position(|b| !(domain_lattice.contains(b.outer.lo) && domain_lattice.contains(b.outer.hi)))
    {
        let body = &scene.bodies[i];
        return Err(invalid(
            path,
            format!("bodies[{i}] ({}).layers", body.kind_name()),
            body.layers(),
            format!(
                "expected walls inside the domain: {} layers at dp = {dp} reach past {:?}..{:?}",
                body.layers(),
                scene.domain.min,
                scene.domain.max
            ),
        ));
    }
    let total: u64 = placed.iter().map(|p| p.outer.points()).sum();
    if total > (1 << 31) {
        return Err(invalid(
            path,
            "resolution",
            dp,
            format!("dp is too small: the bodies span {total} lattice points"),
        ));
    }

    // Which body owns a lattice point, if any.
    let owner = |p: [i64; 3]| -> Option<usize> {
        if let Some(i) = placed.iter().position(|b| b.is_wall(p, dim)) {
            return Some(i);
        }
        let in_solid = placed
            .iter()
            .any(|b| b.shape == Shape::Solid && b.lattice.strictly_inside(p, dim));
        if in_solid {
            return None;
        }
        placed
            .iter()
            .position(|b| b.shape == Shape::Fluid && b.lattice.contains(p))
    };

    // Count first, so every column is allocated once at its final size.
    let mut counts = vec![0usize; placed.len()];
    // The lattice box each body's particles actually fill.
    let mut extent = vec![
        Lattice {
            lo: [i64::MAX; 3],
            hi: [i64::MIN; 3]
        };
        placed.len()
    ];
    for (i, b) in placed.iter().enumerate() {
        b.outer.for_each(|p| {
            if owner(p) == Some(i) {
                counts[i] += 1;
                let e = &mut extent[i];
                for (a, &x) in p.iter().enumerate() {
                    e.lo[a] = e.lo[a].min(x);
                    e.hi[a] = e.hi[a].max(x);
                }
            }
        });
    }
    if let Some(i) = counts.iter().position(|&c| c == 0) {
        let (min, max) = scene.bodies[i].bounds();
        return Err(invalid(
            path,
            format!("bodies[{i}] ({})", scene.bodies[i].kind_name()),
            (min, max),
            format!("expected a body that holds particles at dp = {dp} (it yields none)"),
        ));
    }
    let boundary: usize = placed
        .iter()
        .zip(&counts)
        .filter(|(b, _)| b.shape != Shape::Fluid)
        .map(|(_, c)| c)
        .sum();
    let fluid: usize = counts.iter().sum::<usize>() - boundary;

    let h = phys
        .h
        .unwrap_or(phys.coef_h * (dim as f32 * dp * dp).sqrt());
    let domain_min = v3(&scene.domain.min);
    let domain_max = v3(&scene.domain.max);
    let support = 2.0 * h;
    if let Some(a) = (0..dim).find(|&a| domain_max[a] - domain_min[a] < support) {
        return Err(invalid(
            path,
            "domain",
            (&scene.domain.min, &scene.domain.max),
            format!("expected at least one cell (2h = {support} m) along axis {a}"),
        ));
    }
    // Count the cells in f64 first: with a tiny h the integer product would wrap.
    let cell = support / crate::grid::REACH as f32;
    let cells: f64 = (0..dim)
        .map(|a| {
            ((domain_max[a] - domain_min[a]) as f64 / cell as f64)
                .ceil()
                .max(1.0)
        })
        .product();
    if cells > (1u64 << 30) as f64 {
        return Err(invalid(
            path,
            "domain",
            (&scene.domain.min, &scene.domain.max),
            format!("expected a domain of at most 2^30 cells: it has {cells:.3e} of side {cell} m"),
        ));
    }
    let grid = Grid::new(domain_min, domain_max, support, dim as u32);

    let gravity = match &phys.gravity {
        Some(g) => [g[0], g[1], if dim == 3 { g[2] } else { 0.0 }],
        None => {
            let mut g = [0.0; 3];
            g[up] = -9.81;
            g
        }
    };
    let g_down = -gravity[up];
    let fluid_tops: Vec<(usize, f32, f32)> = placed
        .iter()
        .enumerate()
        .filter(|(_, b)| b.shape == Shape::Fluid)
        .map(|(i, _)| {
            (
                i,
                extent[i].hi[up] as f32 * dp,
                extent[i].lo[up] as f32 * dp,
            )
        })
        .collect();
    let h_swl = phys.h_swl.unwrap_or_else(|| {
        fluid_tops
            .iter()
            .map(|&(_, top, bottom)| top - bottom + dp)
            .fold(0.0, f32::max)
    });
    let c0 = phys
        .sound_speed
        .unwrap_or(phys.coef_sound * (g_down.abs() * h_swl).sqrt());
    if !(c0 > 0.0 && c0.is_finite()) {
        return Err(invalid(
            path,
            "physics.sound_speed",
            phys.sound_speed,
            "expected a speed of sound: without vertical gravity c0 = coef_sound sqrt(g H_swl) is 0",
        ));
    }

    let params = Params::new(ParamsInput {
        dim: dim as u32,
        dp,
        h,
        rho0: phys.rho0,
        c0,
        alpha: phys.alpha,
        cfl: phys.cfl,
        xsph_eps: phys.xsph.unwrap_or(0.0),
        rho_min: phys.rho_min,
        rho_max: phys.rho_max,
        dt_min: scene.run.dt_min,
        gravity,
        domain_min: domain_min.to_array(),
        domain_max: domain_max.to_array(),
    });

    // Hydrostatic start, P = rho0 g (H - z) with H the block's highest particle. Boundary
    // particles within reach of a block's fluid start hydrostatic too, so the walls hold
    // the fluid from the first step instead of giving way while their density builds up;
    // but not the floor in front of a block, where no water or wall stands above it: a
    // hydrostatic floor there would push back the front of a dam break.
    let reach = (2.0 * h / dp).ceil() as i64 + 1;
    let hydrostatic = |p: [i64; 3], own: usize| -> f32 {
        let z = p[up] as f32 * dp;
        let column = fluid_tops.iter().find(|&&(i, _, _)| {
            let l = &extent[i];
            let near = (0..up).all(|a| p[a] >= l.lo[a] - reach && p[a] <= l.hi[a] + reach);
            let covered = || {
                let mut q = p;
                q[up] = l.lo[up];
                owner(q).is_some()
            };
            i == own
                || (placed[own].shape != Shape::Fluid
                    && near
                    && p[up] <= l.hi[up]
                    && (p[up] >= l.lo[up] || covered()))
        });
        match column {
            Some(&(_, top, _)) if g_down > 0.0 => {
                let press = (phys.rho0 * g_down * (top - z)).max(0.0);
                physics::density_for_pressure(&params, press)
            }
            _ => phys.rho0,
        }
    };

    let mut particles = Particles::default();
    let n = fluid + boundary;
    for v in [
        &mut particles.pos,
        &mut particles.vel,
        &mut particles.vel_prev,
    ] {
        v.reserve_exact(n);
    }
    for v in [
        &mut particles.rho,
        &mut particles.rho_prev,
        &mut particles.press,
    ] {
        v.reserve_exact(n);
    }
    particles.kind.reserve_exact(n);
    particles.id.reserve_exact(n);
    let mut world = hecs::World::new();
    // Boundary bodies first: their particles take the first ids and indices.
    for pass in [true, false] {
        for (i, b) in placed.iter().enumerate() {
            if (b.shape != Shape::Fluid) != pass {
                continue;
            }
            let kind = if pass { Kind::BOUNDARY } else { Kind::FLUID };
            b.outer.for_each(|p| {
                if owner(p) == Some(i) {
                    let rho = hydrostatic(p, i);
                    let pos = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) * dp;
                    particles.push(kind, pos, rho, physics::pressure(&params, rho));
                }
            });
            let (min, max) = scene.bodies[i].bounds();
            let (min, max) = (v3(min), v3(max));
            if pass {
                world.spawn((BoundaryBody {
                    body: i,
                    shape: scene.bodies[i].kind_name(),
                    min,
                    max,
                    particles: counts[i],
                },));
            } else {
                world.spawn((FluidBlock {
                    body: i,
                    min,
                    max,
                    particles: counts[i],
                },));
            }
        }
    }
    particles.size_transients(phys.xsph.is_some());

    let lowest_fluid = fluid_tops.iter().map(|t| t.2).fold(f32::INFINITY, f32::min);
    for g in &scene.gauges.heights {
        let mut at = Vec3::ZERO;
        for a in 0..up {
            at[a] = g.at[a];
        }
        at[up] = g.from.unwrap_or(lowest_fluid);
        world.spawn((HeightProbe {
            name: g.name.clone(),
            at,
        },));
    }
    for g in &scene.gauges.pressures {
        let (at, normal) = (v3(&g.at), v3(&g.normal));
        world.spawn((PressureProbe {
            name: g.name.clone(),
            at,
            fluid_at: at + normal * g.offset.unwrap_or(dp),
        },));
    }

    let state = SimState {
        params,
        grid,
        particles,
        order: Vec::with_capacity(n),
        cell_begin: vec![0; grid.nkeys() as usize + 1],
        step: 0,
        time: 0.0,
        dt: 0.0,
        euler_every: phys.euler_every,
        pairs: 0,
        stats: RunStats::default(),
        exclusions: Vec::new(),
        fluid_initial: fluid,
        max_excluded_fraction: scene.run.max_excluded_fraction,
        gauges: crate::state::GaugeLog::default(),
    };
    Ok(Setup {
        state,
        world,
        gauge_interval: scene.gauges.interval,
        shepard_every: phys.shepard_every,
        xsph: phys.xsph.is_some(),
        h_swl,
        fluid,
        boundary,
    })
}
