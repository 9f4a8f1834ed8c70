//! The derive stage: what the scene's fields imply, worked out once. The geometry (dim,
//! dp, h, the domain, the grid's size) comes before the lattice, which it sizes; the
//! physics (gravity, the still-water height, c0 and the rest of `Params`) after it,
//! since the still-water height is the depth of the fluid the lattice holds.

use std::path::Path;

use glam::Vec3;

use super::check;
use super::entities::{HeightProbe, PressureProbe};
use super::lattice::{Counts, Shape, points_of};
use super::model::{DiffusionKind, Resolution, Scene};
use super::resolution;
use crate::error::SceneError;
use crate::params::{Params, ParamsInput};

/// A checked vector of `dim` components as a `Vec3` (z = 0 in 2D).
pub fn v3(v: &[f32], dim: usize) -> Vec3 {
    Vec3::new(v[0], v[1], if dim == 3 { v[2] } else { 0.0 })
}

/// The lattice spacing: the scene's dp, or the one that gives `Particles(n)`.
pub fn spacing(scene: &Scene, path: &Path) -> Result<f32, SceneError> {
    match scene.resolution {
        Resolution::Dp(dp) => Ok(dp),
        Resolution::Particles(n) => resolution::dp_for_count(scene, path, n),
    }
}

/// What sizes the lattice and the grid.
#[derive(Clone, Copy, Debug)]
pub struct Geometry {
    pub dim: usize,
    pub dp: f32,
    pub h: f32,
    pub domain_min: Vec3,
    pub domain_max: Vec3,
    /// Cells of the neighbour-list grid.
    pub cells: u64,
}

impl Geometry {
    pub fn new(scene: &Scene, path: &Path, dp: f32) -> Result<Geometry, SceneError> {
        let dim = scene.dimension as usize;
        let phys = &scene.physics;
        let h = phys
            .h
            .unwrap_or(phys.coef_h * (dim as f32 * dp * dp).sqrt());
        check::smoothing_length(scene, path, dp, h)?;
        let domain_min = v3(&scene.domain.min, dim);
        let domain_max = v3(&scene.domain.max, dim);
        let support = 2.0 * h;
        let short = (0..dim).find(|&a| domain_max[a] - domain_min[a] < support);
        // Count the cells in f64 first: with a tiny h the integer product would wrap.
        let side = support / crate::grid::REACH as f32;
        let cells: f64 = (0..dim)
            .map(|a| {
                ((domain_max[a] - domain_min[a]) as f64 / side as f64)
                    .ceil()
                    .max(1.0)
            })
            .product();
        check::grid(scene, path, support, short, (cells, side))?;
        Ok(Geometry {
            dim,
            dp,
            h,
            domain_min,
            domain_max,
            cells: cells as u64,
        })
    }

    /// Interaction radius 2h.
    pub fn support(&self) -> f32 {
        2.0 * self.h
    }

    pub fn v3(&self, v: &[f32]) -> Vec3 {
        v3(v, self.dim)
    }
}

/// The physical constants, from the geometry and what the lattice holds.
#[derive(Clone, Debug)]
pub struct Constants {
    pub params: Params,
    pub gravity: [f32; 3],
    /// Gravity's pull down the vertical axis.
    pub g_down: f32,
    pub h_swl: f32,
    /// Each fluid block's (body, top, bottom): the heights of its highest and lowest
    /// particles.
    pub fluid_tops: Vec<(usize, f32, f32)>,
    /// The lowest fluid particle's height, where a height gauge's scan starts by
    /// default.
    pub lowest_fluid: f32,
}

impl Constants {
    pub fn new(
        scene: &Scene,
        path: &Path,
        geometry: &Geometry,
        counts: &Counts,
    ) -> Result<Constants, SceneError> {
        let Geometry { dim, dp, h, .. } = *geometry;
        let up = dim - 1;
        let phys = &scene.physics;
        let gravity = match &phys.gravity {
            Some(g) => [g[0], g[1], if dim == 3 { g[2] } else { 0.0 }],
            None => {
                let mut g = [0.0; 3];
                g[up] = -9.81;
                g
            }
        };
        let g_down = -gravity[up];
        let fluid_tops: Vec<(usize, f32, f32)> = scene
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| Shape::of(b) == Shape::Fluid)
            .map(|(i, _)| {
                let e = &counts.extent[i];
                (i, e.hi[up] as f32 * dp, e.lo[up] as f32 * dp)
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
        check::sound_speed(scene, path, c0, g_down, h_swl)?;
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
            domain_min: geometry.domain_min.to_array(),
            domain_max: geometry.domain_max.to_array(),
        });
        let params = match phys.density_diffusion {
            Some(d) => {
                params.with_density_diffusion(d.delta, d.kind != DiffusionKind::MolteniColagrossi)
            }
            None => params,
        };
        check::params(&params, scene, path)?;
        let lowest_fluid = fluid_tops
            .iter()
            .map(|t| t.2)
            .chain(point_spans.iter().map(|s| s.1))
            .fold(f32::INFINITY, f32::min);
        Ok(Constants {
            params,
            gravity,
            g_down,
            h_swl,
            fluid_tops,
            lowest_fluid,
        })
    }
}

/// The scene's gauges as probes: a height gauge's scan starts at its `from` or at the
/// lowest fluid particle, a pressure gauge's fluid-side point is `offset` (default dp)
/// off the wall.
pub fn probes(
    scene: &Scene,
    path: &Path,
    geometry: &Geometry,
    physics: &Constants,
) -> Result<(Vec<HeightProbe>, Vec<PressureProbe>), SceneError> {
    let up = geometry.dim - 1;
    let heights = scene
        .gauges
        .heights
        .iter()
        .map(|g| {
            let mut at = Vec3::ZERO;
            for a in 0..up {
                at[a] = g.at[a];
            }
            at[up] = g.from.unwrap_or(physics.lowest_fluid);
            HeightProbe {
                name: g.name.clone(),
                at,
            }
        })
        .collect();
    let mut pressures = Vec::with_capacity(scene.gauges.pressures.len());
    for (i, g) in scene.gauges.pressures.iter().enumerate() {
        let (at, normal) = (geometry.v3(&g.at), geometry.v3(&g.normal));
        let fluid_at = at + normal * g.offset.unwrap_or(geometry.dp);
        check::probe_point(path, i, g.offset, fluid_at)?;
        pressures.push(PressureProbe {
            name: g.name.clone(),
            at,
            fluid_at,
        });
    }
    Ok((heights, pressures))
}
