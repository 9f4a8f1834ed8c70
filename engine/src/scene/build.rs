//! The build stage: allocates every column once at the size the lattice stage counted,
//! fills it, and stores the scene's entities.

use std::path::Path;

use glam::Vec3;

use super::check;
use super::derive::Geometry;
use super::entities::{Face, ForceProbe, SceneBody, faces, ghost_offset, rests_against};
use super::lattice::{Shape, owner, points_of};
use super::model::{BoundaryKind, DensityDiffusion, Integrator, Scene};
use super::stages::{Prepared, prepare};
use crate::error::SceneError;
use crate::grid::Grid;
use crate::particles::{Kind, Particles};
use crate::physics;
use crate::state::{GaugeLog, RunStats, SimState};

/// What a scene builds: the state a pipeline steps and the scene's entities.
pub struct Setup {
    pub state: SimState,
    /// The bodies (`SceneBody`) and probes (`HeightProbe`, `PressureProbe`, `ForceProbe`).
    pub world: hecs::World,
    /// Simulated seconds between gauge samples.
    pub gauge_interval: f64,
    pub shepard_every: Option<u32>,
    pub xsph: bool,
    pub density_diffusion: Option<DensityDiffusion>,
    pub h_swl: f32,
    pub fluid: usize,
    pub boundary: usize,
    /// `physics.boundary`: with `Modified`, the state holds the ghost offsets.
    pub boundary_kind: BoundaryKind,
    /// `physics.no_penetration`: `deflect` corrects the fluid's velocity at the walls.
    pub no_penetration: bool,
    /// `run.max_clamped_steps`, for the dt reduction that enforces it.
    pub max_clamped_steps: Option<u64>,
    pub integrator: Integrator,
    /// `run.rebalance`, for a distributed run.
    pub rebalance: f32,
    /// `run.overlap`, for a distributed run.
    pub overlap: bool,
    /// Under mDBC, whether some wall particle within the fluid's reach has no ghost
    /// offset: `mirror` leaves it a dynamic one, whose density the boundary's continuity
    /// (`confine`) must carry. Taken over the whole scene when it is built, so every
    /// rank of a distributed run, holding its part, assembles the same pipeline.
    pub dynamic_walls: bool,
}

pub fn build(scene: &Scene, path: &Path) -> Result<Setup, SceneError> {
    let prepared = prepare(scene, path)?;
    let phys = &scene.physics;
    let (fluid, boundary) = (prepared.counts.fluid, prepared.counts.boundary);
    let g = &prepared.geometry;
    let grid = Grid::new(g.domain_min, g.domain_max, g.support(), g.dim as u32);
    let n = fluid + boundary;
    let keys = grid.nkeys() as usize + 1;
    let modified = phys.boundary == BoundaryKind::Modified;
    let (mut particles, order, cell_begin) = allocate(
        path,
        g.dp,
        n,
        keys,
        phys.xsph.is_some(),
        modified,
        phys.no_penetration,
    )?;
    let mut world = hecs::World::new();
    let dynamic_walls = fill(scene, &prepared, &mut particles, &mut world, modified);
    let params = &prepared.physics.params;
    let gravity = &prepared.physics.gravity[..g.dim];
    check::hydrostatic_start(scene, path, &particles, params, gravity)?;
    particles.size_transients(phys.xsph.is_some(), phys.no_penetration);
    if phys.integrator == Integrator::Symplectic {
        particles.pos_prev.resize(n, Vec3::ZERO);
    }
    let (heights, pressures) = &prepared.probes;
    world.spawn_batch(heights.iter().map(|p| (p.clone(),)));
    world.spawn_batch(pressures.iter().map(|p| (p.clone(),)));
    let forces: Vec<ForceProbe> = scene
        .gauges
        .forces
        .iter()
        .filter_map(|f| {
            let mut bodies = world.query::<&SceneBody>();
            let body = bodies.iter().find(|b| b.index == f.body)?;
            Some(ForceProbe {
                name: f.name.clone(),
                ids: body.ids.clone(),
            })
        })
        .collect();
    world.spawn_batch(forces.into_iter().map(|p| (p,)));

    let state = SimState {
        params: *params,
        grid,
        particles,
        order,
        cell_begin,
        step: 0,
        time: 0.0,
        dt: 0.0,
        // Symplectic's first step (PHYSICS.md).
        dt_next: params.h / params.c0,
        euler_every: phys.euler_every.get(),
        pairs: 0,
        stats: RunStats::default(),
        exclusions: Vec::new(),
        fluid_initial: fluid,
        max_excluded_fraction: scene.run.max_excluded_fraction,
        gauges: GaugeLog::default(),
        lanes: crate::Lanes::best(),
    };
    Ok(Setup {
        state,
        world,
        gauge_interval: scene.gauges.interval,
        shepard_every: phys.shepard_every,
        xsph: phys.xsph.is_some(),
        density_diffusion: phys.density_diffusion,
        h_swl: prepared.physics.h_swl,
        fluid,
        boundary,
        boundary_kind: phys.boundary,
        no_penetration: phys.no_penetration,
        max_clamped_steps: scene.run.max_clamped_steps,
        rebalance: scene.run.rebalance,
        overlap: scene.run.overlap,
        integrator: phys.integrator,
        dynamic_walls,
    })
}

/// Every column, the transients and the sort's included, reserved fallibly: a scene
/// under the limits can still ask for more memory than the machine has, and what the
/// allocator refuses is then an error rather than an abort (an OS that overcommits may
/// still grant more than it can back).
fn allocate(
    path: &Path,
    dp: f32,
    n: usize,
    keys: usize,
    xsph: bool,
    ghost: bool,
    deflection: bool,
) -> Result<(Particles, Vec<u32>, Vec<u32>), SceneError> {
    let no_memory = |e| check::out_of_memory(path, dp, n, keys, e);
    let mut particles = Particles::default();
    let mut vec3s = vec![
        &mut particles.pos,
        &mut particles.vel,
        &mut particles.vel_prev,
        &mut particles.acc,
    ];
    if xsph {
        vec3s.push(&mut particles.vel_move);
    }
    if ghost {
        vec3s.push(&mut particles.ghost);
    }
    if deflection {
        vec3s.push(&mut particles.deflection);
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
    Ok((particles, order, cell_begin))
}

/// Makes every body's particles, boundary bodies first so that theirs take the first
/// ids and indices, and spawns each body; with `ghost` (mDBC), each particle's ghost
/// offset too, from its body's lattice box (zero for fluid). Returns whether a wall
/// particle the fluid can reach has none (`Setup::dynamic_walls`).
///
/// A solid's particle with no ghost is `layers` or more spacings behind each of its wet
/// faces, and the fluid stays beyond their interface, half a spacing out: with
/// `(layers + 1/2) dp >= 2h` no fluid particle comes within its kernel's reach (the
/// middle of the bottom wall of a box on the floor, three layers deep).
fn fill(
    scene: &Scene,
    prepared: &Prepared,
    particles: &mut Particles,
    world: &mut hecs::World,
    ghost: bool,
) -> bool {
    let mut dynamic_walls = false;
    let Prepared {
        geometry: g,
        placement,
        ..
    } = prepared;
    let params = &prepared.physics.params;
    let start = Start::new(prepared);
    let walls: Vec<Option<(Shape, Vec3, Vec3)>> = placement
        .placed
        .iter()
        .zip(&scene.bodies)
        .map(|(b, body)| {
            let (min, max) = body.bounds().filter(|_| b.shape.is_boundary())?;
            Some((b.shape, g.v3(min), g.v3(max)))
        })
        .collect();
    for pass in [true, false] {
        for (i, b) in placement.placed.iter().enumerate() {
            if b.shape.is_boundary() != pass {
                continue;
            }
            let kind = if pass { Kind::BOUNDARY } else { Kind::FLUID };
            let first = particles.len();
            b.outer.for_each(|p| {
                if owner(&placement.placed, p, g.dim) == Some(i) {
                    let rho = start.density(p, i);
                    let pos = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) * g.dp;
                    particles.push(kind, pos, rho, physics::pressure(params, rho));
                }
            });
            let body = &scene.bodies[i];
            for q in points_of(body) {
                let rho = scene.physics.rho0;
                particles.push(kind, g.v3(q), rho, physics::pressure(params, rho));
            }
            let (min, max) = match body.bounds() {
                Some((min, max)) => (g.v3(min), g.v3(max)),
                None => points_of(body)
                    .iter()
                    .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), q| {
                        (lo.min(g.v3(q)), hi.max(g.v3(q)))
                    }),
            };
            let wet = wet_faces_of(b.shape, faces(b.shape, min, max, g.dim), i, &walls, g);
            let wet_faces = |all: Vec<Face>| -> Vec<Face> {
                all.into_iter()
                    .zip(&wet)
                    .filter(|&(_, &w)| w)
                    .map(|(f, _)| f)
                    .collect()
            };
            if ghost {
                // The faces of the lattice box are the planes of the wall's fluid-side
                // layer, where the particles are (the scene's box need not lie on the
                // lattice).
                let l = &b.lattice;
                let corner = |c: [i64; 3]| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32) * g.dp;
                let layer = wet_faces(faces(b.shape, corner(l.lo), corner(l.hi), g.dim));
                let Particles { pos, ghost, .. } = &mut *particles;
                ghost.extend(
                    pos[first..]
                        .iter()
                        .map(|&r| ghost_offset(b.shape, &layer, body.layers(), g.dp, r)),
                );
                let buried = b.shape == Shape::Solid
                    && (body.layers() as f32 + 0.5) * g.dp >= 2.0 * params.h;
                dynamic_walls |= pass && !buried && ghost[first..].contains(&Vec3::ZERO);
            }
            if let Some(v) = body.velocity() {
                let v = g.v3(v);
                particles.vel[first..].fill(v);
                particles.vel_prev[first..].fill(v);
            }
            world.spawn((SceneBody {
                index: i,
                shape: b.shape,
                bounds: (min, max),
                ids: first as u32..particles.len() as u32,
                faces: wet_faces(faces(b.shape, min, max, g.dim)),
            },));
        }
    }
    dynamic_walls
}

/// Which of a body's `faces` (its scene box's, in `faces`' order) are wet: all of a
/// tank's, and a solid's but those that rest against another of the `walls` (the
/// boundary bodies' boxes, `None` for the others; body `i` is this one).
fn wet_faces_of(
    shape: Shape,
    faces: Vec<Face>,
    i: usize,
    walls: &[Option<(Shape, Vec3, Vec3)>],
    g: &Geometry,
) -> Vec<bool> {
    if shape != Shape::Solid {
        return vec![true; faces.len()];
    }
    let others: Vec<_> = walls
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != i)
        .filter_map(|(_, w)| *w)
        .collect();
    faces
        .iter()
        .map(|f| !rests_against(f, &others, g.dim, 0.5 * g.dp))
        .collect()
}

/// The hydrostatic start, P = rho0 g (H - z) with H the block's highest particle.
/// Boundary particles within reach of a block's fluid start hydrostatic too, so the
/// walls hold the fluid from the first step instead of giving way while their density
/// builds up; but not the floor in front of a block, where no water or wall stands
/// above it: a hydrostatic floor there would push back the front of a dam break.
struct Start<'a> {
    prepared: &'a Prepared,
    /// Lattice points from a block within which a wall particle counts as beside it.
    reach: i64,
}

impl<'a> Start<'a> {
    fn new(prepared: &'a Prepared) -> Start<'a> {
        let g = &prepared.geometry;
        Start {
            prepared,
            reach: (g.support() / g.dp).ceil() as i64 + 1,
        }
    }

    /// The starting density of the lattice point `p` that body `own` owns.
    fn density(&self, p: [i64; 3], own: usize) -> f32 {
        let Prepared {
            geometry: g,
            placement,
            counts,
            physics: phys,
            ..
        } = self.prepared;
        let (up, reach) = (g.dim - 1, self.reach);
        let placed = &placement.placed;
        let z = p[up] as f32 * g.dp;
        let column = phys.fluid_tops.iter().find(|&&(i, _, _)| {
            let l = &counts.extent[i];
            let near = (0..up).all(|a| p[a] >= l.lo[a] - reach && p[a] <= l.hi[a] + reach);
            let covered = || {
                let mut q = p;
                q[up] = l.lo[up];
                owner(placed, q, g.dim).is_some()
            };
            i == own
                || (placed[own].shape != Shape::Fluid
                    && near
                    && p[up] <= l.hi[up]
                    && (p[up] >= l.lo[up] || covered()))
        });
        let rho0 = phys.params.rho0;
        match column {
            Some(&(_, top, _)) if phys.g_down > 0.0 => {
                let press = (rho0 * phys.g_down * (top - z)).max(0.0);
                physics::density_for_pressure(&phys.params, press)
            }
            _ => rho0,
        }
    }
}
