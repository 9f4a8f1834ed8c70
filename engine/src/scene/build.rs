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
    /// `run.max_clamped_steps`, for the dt reduction that enforces it.
    pub max_clamped_steps: Option<u64>,
}

/// The positions of a `Points` body; none for any other.
fn points_of(body: &Body) -> &[Vec<f32>] {
    match body {
        Body::Points { positions, .. } => positions,
        _ => &[],
    }
}

/// A body's box in lattice indices (inclusive). In 2D the third axis is 0..=0.
#[derive(Clone, Copy)]
struct Lattice {
    lo: [i64; 3],
    hi: [i64; 3],
}

impl Lattice {
    /// No point at all (lo above hi on every axis).
    const EMPTY: Lattice = Lattice {
        lo: [0; 3],
        hi: [-1; 3],
    };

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

    /// u128: three axes of up to 2^31 points each would overflow a u64.
    fn points(&self) -> u128 {
        (0..3)
            .map(|a| (self.hi[a] - self.lo[a] + 1).max(0) as u128)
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
    /// Particles at given points, off the lattice: the body owns no lattice point.
    Points,
}

impl Shape {
    fn is_boundary(self) -> bool {
        matches!(self, Shape::Tank | Shape::Solid)
    }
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
            Shape::Fluid | Shape::Points => false,
            Shape::Tank => p[up] <= l.lo[up] || (0..up).any(|a| p[a] <= l.lo[a] || p[a] >= l.hi[a]),
            Shape::Solid => (0..dim).any(|a| p[a] < l.lo[a] + n || p[a] > l.hi[a] - n),
        }
    }
}

/// The most lattice points the bodies' boxes may span, walls' layers included, and so
/// the most particles a scene can make: particle ids and the sort's permutation are
/// u32, and the builder visits every point of every box. 2^31 keeps the ids clear of
/// u32's end; a machine's memory gives out long before (189 bytes a particle, about
/// 400 GB here), and a real scene is far below it (SPHERIC Test 2 with a million
/// particles spans 5.2e6 points).
pub const MAX_LATTICE_POINTS: u64 = 1 << 31;

/// The most cells the grid may have: sort keys are u32 and there are 2 ncells + 1 of
/// them (`Grid::nkeys`), so 2^31 cells would wrap; 2^30 keeps the last key in range
/// with the cell table at 8 GiB, while SPHERIC Test 2 with a million particles has
/// 1.5e6 cells.
pub const MAX_CELLS: u64 = 1 << 30;

/// What a valid scene asks of the builder, known before any particle is placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    pub dp: f32,
    pub h: f32,
    /// Lattice points the bodies' boxes span, walls' layers included: what the builder
    /// visits, and a bound on the particles it makes.
    pub lattice_points: u64,
    /// Cells of the neighbour-list grid.
    pub cells: u64,
}

/// What `layout` works out for `build`, beside the footprint.
struct Layout {
    footprint: Footprint,
    placed: Vec<Placed>,
}

/// Validates a scene and sizes what building it asks for, without placing a particle,
/// so that a caller can tell the cost of a build before paying for it. Every limit on
/// memory is enforced here, before anything is allocated; `build` runs it first.
pub fn check(scene: &Scene, path: &Path) -> Result<Footprint, SceneError> {
    layout(scene, path).map(|l| l.footprint)
}

/// The lattice spacing: the scene's dp, or the one that spreads `Particles(n)` over the
/// fluid bodies.
fn spacing(scene: &Scene, path: &Path) -> Result<f32, SceneError> {
    let dim = scene.dimension as usize;
    match scene.resolution {
        Resolution::Dp(dp) => Ok(dp),
        Resolution::Particles(n) => {
            let volume: f64 = scene
                .bodies
                .iter()
                .filter(|b| matches!(b, Body::Fluid { .. }))
                .filter_map(Body::bounds)
                .map(|(min, max)| (0..dim).map(|a| (max[a] - min[a]) as f64).product::<f64>())
                .sum();
            if volume.is_nan() || volume <= 0.0 {
                return Err(invalid(
                    path,
                    "resolution.Particles",
                    n,
                    "expected the fluid bodies to have a volume to fill",
                ));
            }
            let dp = (volume / n as f64).powf(1.0 / dim as f64) as f32;
            if !(dp.is_finite() && dp > 0.0) {
                return Err(invalid(
                    path,
                    "resolution.Particles",
                    n,
                    format!(
                        "expected a count that gives a spacing f32 can hold: {volume:e} m^{dim} \
                         of fluid over {n} particles gives dp = {dp:?}"
                    ),
                ));
            }
            Ok(dp)
        }
    }
}

fn layout(scene: &Scene, path: &Path) -> Result<Layout, SceneError> {
    validate(scene, path)?;
    let dim = scene.dimension as usize;
    let v3 = |v: &[f32]| Vec3::new(v[0], v[1], if dim == 3 { v[2] } else { 0.0 });
    let phys = &scene.physics;
    let dp = spacing(scene, path)?;

    // Bounding the domain's span in lattice points bounds every lattice index: a body
    // lies inside the domain, and an f32 coordinate is at most 2^24 times the smallest
    // nonzero span it can have with another, so no index reaches 2^55 and the i64
    // arithmetic on them cannot overflow.
    for a in 0..dim {
        let span = (scene.domain.max[a] as f64 - scene.domain.min[a] as f64) / dp as f64;
        if span > MAX_LATTICE_POINTS as f64 {
            return Err(invalid(
                path,
                "resolution",
                dp,
                format!(
                    "dp is too small for the domain: it spans {span:.2e} lattice points along \
                     axis {a}, over the limit of 2^31; expected a larger dp"
                ),
            ));
        }
    }

    let placed: Vec<Placed> = scene
        .bodies
        .iter()
        .map(|b| {
            let shape = match b {
                Body::Fluid { .. } => Shape::Fluid,
                Body::Tank { .. } => Shape::Tank,
                Body::Solid { .. } => Shape::Solid,
                Body::Points { .. } => Shape::Points,
            };
            let lattice = match b.bounds() {
                Some((min, max)) => Lattice::new(v3(min), v3(max), dp, dim),
                None => Lattice::EMPTY,
            };
            Placed::new(shape, lattice, b.layers(), dim)
        })
        .collect();
    let domain_lattice = Lattice::new(v3(&scene.domain.min), v3(&scene.domain.max), dp, dim);
    if let Some(i) = placed.iter().position(|b| {
        b.shape != Shape::Points
            && !(domain_lattice.contains(b.outer.lo) && domain_lattice.contains(b.outer.hi))
    }) {
        let body = &scene.bodies[i];
        return Err(invalid(
            path,
            format!("bodies[{i}] ({}).layers", body.kind_name()),
            body.layers(),
            format!(
                "expected walls inside the domain: {} layers at dp = {dp:?} reach past {:?}..{:?}",
                body.layers(),
                scene.domain.min,
                scene.domain.max
            ),
        ));
    }
    let total: u128 = placed.iter().map(|p| p.outer.points()).sum::<u128>()
        + scene
            .bodies
            .iter()
            .map(|b| points_of(b).len() as u128)
            .sum::<u128>();
    if total > MAX_LATTICE_POINTS as u128 {
        return Err(invalid(
            path,
            "resolution",
            dp,
            format!(
                "dp is too small: the bodies span {:.2e} lattice points, over the limit of \
                 2^31 (particle ids are u32); expected a larger dp",
                total as f64
            ),
        ));
    }

    let h = phys
        .h
        .unwrap_or(phys.coef_h * (dim as f32 * dp * dp).sqrt());
    if !(h.is_finite() && h > 0.0) {
        // A given h is validated: only coef_h sqrt(dim dp^2) can overflow or underflow,
        // and where dim dp^2 already does, dp is what to change.
        let dp2 = dim as f32 * dp * dp;
        if !(dp2.is_finite() && dp2 > 0.0) {
            return Err(invalid(
                path,
                "resolution",
                dp,
                format!("expected a dp whose square f32 can hold (dim dp^2 is {dp2:?})"),
            ));
        }
        return Err(invalid(
            path,
            "physics.coef_h",
            phys.coef_h,
            format!(
                "expected a coef_h that gives a finite h > 0 at dp = {dp:?}: \
                 h = coef_h sqrt(dim dp^2) is {h:?}"
            ),
        ));
    }
    let domain_min = v3(&scene.domain.min);
    let domain_max = v3(&scene.domain.max);
    let support = 2.0 * h;
    if let Some(a) = (0..dim).find(|&a| domain_max[a] - domain_min[a] < support) {
        return Err(invalid(
            path,
            "domain",
            (&scene.domain.min, &scene.domain.max),
            format!("expected at least one cell (2h = {support:?} m) along axis {a}"),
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
    if cells > MAX_CELLS as f64 {
        return Err(invalid(
            path,
            "domain",
            (&scene.domain.min, &scene.domain.max),
            format!(
                "expected a domain of at most 2^30 cells (sort keys are u32): it has \
                 {cells:.3e} of side {cell:?} m"
            ),
        ));
    }
    Ok(Layout {
        footprint: Footprint {
            dp,
            h,
            lattice_points: total as u64,
            cells: cells as u64,
        },
        placed,
    })
}

pub fn build(scene: &Scene, path: &Path) -> Result<Setup, SceneError> {
    let Layout { footprint, placed } = layout(scene, path)?;
    let Footprint { dp, h, .. } = footprint;
    let dim = scene.dimension as usize;
    let up = dim - 1;
    let v3 = |v: &[f32]| Vec3::new(v[0], v[1], if dim == 3 { v[2] } else { 0.0 });
    let phys = &scene.physics;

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
        counts[i] += points_of(&scene.bodies[i]).len();
    }
    if let Some(i) = counts.iter().position(|&c| c == 0) {
        let (min, max) = scene.bodies[i].bounds().unwrap_or_default();
        return Err(invalid(
            path,
            format!("bodies[{i}] ({})", scene.bodies[i].kind_name()),
            (min, max),
            format!("expected a body that holds particles at dp = {dp:?} (it yields none)"),
        ));
    }
    let boundary: usize = placed
        .iter()
        .zip(&counts)
        .filter(|(b, _)| b.shape.is_boundary())
        .map(|(_, c)| c)
        .sum();
    let fluid: usize = counts.iter().sum::<usize>() - boundary;

    let domain_min = v3(&scene.domain.min);
    let domain_max = v3(&scene.domain.max);
    let support = 2.0 * h;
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
    // The vertical span (top, bottom) of each Points body, which has no lattice extent.
    let point_spans: Vec<(f32, f32)> = scene
        .bodies
        .iter()
        .map(points_of)
        .filter(|p| !p.is_empty())
        .map(|p| {
            p.iter().fold((f32::MIN, f32::MAX), |(top, bottom), q| {
                (top.max(q[up]), bottom.min(q[up]))
            })
        })
        .collect();
    let h_swl = phys.h_swl.unwrap_or_else(|| {
        fluid_tops
            .iter()
            .map(|&(_, top, bottom)| (top, bottom))
            .chain(point_spans.iter().copied())
            .map(|(top, bottom)| top - bottom + dp)
            .fold(0.0, f32::max)
    });
    let c0 = phys
        .sound_speed
        .unwrap_or(phys.coef_sound * (g_down.abs() * h_swl).sqrt());
    if c0 == 0.0 {
        return Err(invalid(
            path,
            "physics.sound_speed",
            phys.sound_speed,
            "expected a speed of sound: without vertical gravity c0 = coef_sound sqrt(g H_swl) is 0",
        ));
    }
    if !c0.is_finite() {
        // A given speed of sound is validated: only the derived one can overflow.
        return Err(invalid(
            path,
            "physics.coef_sound",
            phys.coef_sound,
            format!(
                "expected a finite speed of sound: c0 = coef_sound sqrt(g H_swl) is {c0:?} \
                 (g = {g_down:?} m/s^2, H_swl = {h_swl:?} m)"
            ),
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
    check_params(&params, scene, path)?;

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
    let keys = grid.nkeys() as usize + 1;
    // Every column, the transients and the sort's included, is reserved here, fallibly:
    // a scene under the limits can still ask for more memory than the machine has, and
    // what the allocator refuses is then an error rather than an abort (an OS that
    // overcommits may still grant more than it can back).
    let no_memory = |e: std::collections::TryReserveError| {
        invalid(
            path,
            "resolution",
            dp,
            format!(
                "expected a dp whose particles fit in memory: {n} particles and {keys} cell \
                 keys could not be allocated ({e})"
            ),
        )
    };
    let mut vec3s = vec![
        &mut particles.pos,
        &mut particles.vel,
        &mut particles.vel_prev,
        &mut particles.acc,
    ];
    if phys.xsph.is_some() {
        vec3s.push(&mut particles.vel_move);
    }
    for v in vec3s {
        v.try_reserve_exact(n).map_err(no_memory)?;
    }
    for v in [
        &mut particles.rho,
        &mut particles.rho_prev,
        &mut particles.press,
        &mut particles.drho,
        &mut particles.visc_max,
    ] {
        v.try_reserve_exact(n).map_err(no_memory)?;
    }
    particles.kind.try_reserve_exact(n).map_err(no_memory)?;
    for v in [&mut particles.id, &mut particles.key] {
        v.try_reserve_exact(n).map_err(no_memory)?;
    }
    let mut order = Vec::new();
    order.try_reserve_exact(n).map_err(no_memory)?;
    let mut cell_begin = Vec::new();
    cell_begin.try_reserve_exact(keys).map_err(no_memory)?;
    cell_begin.resize(keys, 0);
    let mut world = hecs::World::new();
    // Boundary bodies first: their particles take the first ids and indices.
    for pass in [true, false] {
        for (i, b) in placed.iter().enumerate() {
            if b.shape.is_boundary() != pass {
                continue;
            }
            let kind = if pass { Kind::BOUNDARY } else { Kind::FLUID };
            let first = particles.len();
            b.outer.for_each(|p| {
                if owner(p) == Some(i) {
                    let rho = hydrostatic(p, i);
                    let pos = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) * dp;
                    particles.push(kind, pos, rho, physics::pressure(&params, rho));
                }
            });
            let body = &scene.bodies[i];
            for q in points_of(body) {
                let rho = phys.rho0;
                particles.push(kind, v3(q), rho, physics::pressure(&params, rho));
            }
            if let Some(v) = body.velocity() {
                let v = v3(v);
                particles.vel[first..].fill(v);
                particles.vel_prev[first..].fill(v);
            }
            let (min, max) = match body.bounds() {
                Some((min, max)) => (v3(min), v3(max)),
                None => points_of(body)
                    .iter()
                    .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), q| {
                        (lo.min(v3(q)), hi.max(v3(q)))
                    }),
            };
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
    if let Some(i) =
        (0..n).find(|&i| !(particles.rho[i].is_finite() && particles.press[i].is_finite()))
    {
        return Err(invalid(
            path,
            "physics.gravity",
            &gravity[..dim],
            format!(
                "expected a hydrostatic start that f32 can hold: particle {i} at {} starts \
                 with rho = {:?}, p = {:?} (rho0 = {:?} kg/m^3, B = {:?} Pa)",
                particles.pos[i], particles.rho[i], particles.press[i], phys.rho0, params.tait_b
            ),
        ));
    }
    particles.size_transients(phys.xsph.is_some());

    let lowest_fluid = fluid_tops
        .iter()
        .map(|t| t.2)
        .chain(point_spans.iter().map(|s| s.1))
        .fold(f32::INFINITY, f32::min);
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
    for (i, g) in scene.gauges.pressures.iter().enumerate() {
        let (at, normal) = (v3(&g.at), v3(&g.normal));
        let fluid_at = at + normal * g.offset.unwrap_or(dp);
        if !fluid_at.is_finite() {
            return Err(invalid(
                path,
                format!("gauges.pressures[{i}].offset"),
                g.offset,
                format!(
                    "expected a fluid-side point f32 can hold: at + offset normal is {fluid_at}"
                ),
            ));
        }
        world.spawn((PressureProbe {
            name: g.name.clone(),
            at,
            fluid_at,
        },));
    }

    let state = SimState {
        params,
        grid,
        particles,
        order,
        cell_begin,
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
        max_clamped_steps: scene.run.max_clamped_steps,
    })
}

/// Derived constants that valid inputs can still push out of f32's range (c0 = 1e20 m/s
/// gives B = inf): the first step would turn them into NaN, far from the field that
/// caused it.
fn check_params(p: &Params, scene: &Scene, path: &Path) -> Result<(), SceneError> {
    let phys = &scene.physics;
    let fine = |x: f32| x.is_finite() && x > 0.0;
    if !(fine(p.mass) && fine(p.inv_rho0)) {
        return Err(invalid(
            path,
            "physics.rho0",
            phys.rho0,
            format!(
                "expected a density whose particle mass rho0 dp^{} f32 can hold: at dp = {:?} \
                 m = {:?} kg and 1/rho0 = {:?}",
                p.dim, p.dp, p.mass, p.inv_rho0
            ),
        ));
    }
    if !fine(p.tait_b) {
        let (field, value) = match phys.sound_speed {
            Some(c) => ("physics.sound_speed", c),
            None => ("physics.coef_sound", phys.coef_sound),
        };
        return Err(invalid(
            path,
            field,
            value,
            format!(
                "expected a speed of sound whose Tait B = c0^2 rho0 / 7 f32 can hold: \
                 c0 = {:?} m/s gives B = {:?} Pa",
                p.c0, p.tait_b
            ),
        ));
    }
    if !(fine(p.kernel_w) && p.kernel_f.is_finite() && p.kernel_f < 0.0 && fine(p.eta2)) {
        let (field, value) = match phys.h {
            Some(h) => ("physics.h", h),
            None => ("physics.coef_h", phys.coef_h),
        };
        return Err(invalid(
            path,
            field,
            value,
            format!(
                "expected a smoothing length whose kernel constants f32 can hold: h = {:?} m \
                 gives alpha_D = {:?}, -5 alpha_D / h^2 = {:?}, eta^2 = {:?}",
                p.h, p.kernel_w, p.kernel_f, p.eta2
            ),
        ));
    }
    Ok(())
}
