use std::ops::Range;

use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::{gradient_factor, kernel, q_of, sound_speed, viscosity_pi};
use sluice_engine::{Grid, Params};

use crate::neighbours::{hits, rows};

/// The sorted particle columns the gauges read.
pub struct Columns<'a> {
    pub pos: &'a [Vec3],
    pub rho: &'a [f32],
    pub press: &'a [f32],
}

/// Sums `f(b, W_pb)` over the particles of one kind (key offset 0: boundary, ncells:
/// fluid) within 2h of a point.
fn sum_near(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    point: Vec3,
    offset: u32,
    mut f: impl FnMut(usize, f32),
) {
    let four_h2 = 4.0 * p.h * p.h;
    for (start, end) in rows(grid, cell_begin, grid.coords(point), offset) {
        for (b, _, r2) in hits(c.pos, start, end, point, four_h2) {
            f(b, kernel(p, r2));
        }
    }
}

/// Kernel completeness of the fluid at a point, `sum_b (m / rho_b) W_pb`.
pub fn completeness(p: &Params, grid: &Grid, cell_begin: &[u32], c: &Columns, point: Vec3) -> f32 {
    let mut sum = 0.0;
    sum_near(p, grid, cell_begin, c, point, grid.ncells(), |b, w| {
        sum += p.mass / c.rho[b] * w
    });
    sum
}

/// Water height at a vertical line (eq. 5, with DualSPHysics' JGaugeSwl mass
/// `m sum_b V_b W_pb` and mass limit, 0.5 m in 3D and 0.4 m in 2D), interpolated linearly
/// between the two points, dp/4 apart, that bracket the crossing. A dry line reads `from`.
///
/// Deviation: the line is scanned from the top down, not from `from` up. Near the floor
/// only fluid above a point counts, so the mass of a thin sheet (two or three particles
/// deep, as a dam-break front is at coarse resolution) stays near the limit at its
/// bottom; scanning up from the floor then reads it dry, scanning down finds its surface.
pub fn height(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    from: Vec3,
    top: f32,
) -> f32 {
    let up = p.dim as usize - 1;
    let limit = if p.dim == 3 { 0.5 } else { 0.4 } * p.mass;
    let step = 0.25 * p.dp;
    let mass = |z: f32| {
        let mut point = from;
        point[up] = z;
        p.mass * completeness(p, grid, cell_begin, c, point)
    };
    let mut z = top;
    let mut above = mass(z);
    if above >= limit {
        return top;
    }
    while z > from[up] {
        let below_z = (z - step).max(from[up]);
        let below = mass(below_z);
        if below >= limit {
            return below_z + (z - below_z) * (below - limit) / (below - above);
        }
        (z, above) = (below_z, below);
    }
    from[up]
}

/// Pressure at a sensor from the boundary particles around it (eq. 8):
/// `sum_b P_b W_pb / sum_b W_pb`; 0 with no boundary particle in reach.
pub fn boundary_pressure(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    at: Vec3,
) -> f32 {
    let (mut num, mut den) = (0.0f32, 0.0f32);
    sum_near(p, grid, cell_begin, c, at, 0, |b, w| {
        num += c.press[b] * w;
        den += w;
    });
    if den > 0.0 { num / den } else { 0.0 }
}

/// Fluid pressure at a point off the wall, Shepard-normalised:
/// `sum_b P_b V_b W_pb / sum_b V_b W_pb`; 0 when no fluid is in reach (a dry sensor).
pub fn fluid_pressure(p: &Params, grid: &Grid, cell_begin: &[u32], c: &Columns, at: Vec3) -> f32 {
    let (mut num, mut den) = (0.0f32, 0.0f32);
    sum_near(p, grid, cell_begin, c, at, grid.ncells(), |b, w| {
        let vw = w / c.rho[b];
        num += c.press[b] * vw;
        den += vw;
    });
    if den > 0.0 { num / den } else { 0.0 }
}

/// What a force gauge reads besides `Columns`.
pub struct BodyColumns<'a> {
    pub vel: &'a [Vec3],
    pub id: &'a [u32],
    /// Particles left out of the sum (a distributed rank's halo, whose owner counts
    /// them); empty for none.
    pub skip: &'a [bool],
}

/// Boundary particles per partial sum of `body_force`: the sum's order is fixed by the
/// data, so the force is the same bits for any thread count.
pub const FORCE_CHUNK: usize = 256;

/// The force the fluid exerts on the body whose particles carry `ids`: over its
/// particles b and their fluid neighbours a, `m_a m_b (P_b / rho_b^2 + P_a / rho_a^2 +
/// Pi_ab) grad_a W_ab`, the opposite of what `interact` adds to the fluid's momentum for
/// the same pair (the same terms, in the same order). Summed in chunks of
/// `FORCE_CHUNK` boundary particles, then over the chunks in order.
pub fn body_force(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    body: &BodyColumns,
    ids: &Range<u32>,
) -> Vec3 {
    let boundary = cell_begin[grid.ncells() as usize] as usize;
    let partials: Vec<Vec3> = (0..boundary)
        .into_par_iter()
        .step_by(FORCE_CHUNK)
        .map(|start| {
            (start..(start + FORCE_CHUNK).min(boundary))
                .filter(|&b| {
                    ids.contains(&body.id[b]) && !body.skip.get(b).copied().unwrap_or(false)
                })
                .fold(Vec3::ZERO, |f, b| {
                    f + particle_force(p, grid, cell_begin, c, body, b)
                })
        })
        .collect();
    partials.into_iter().fold(Vec3::ZERO, |f, x| f + x)
}

/// The fluid's force on boundary particle `b`.
fn particle_force(
    p: &Params,
    grid: &Grid,
    cell_begin: &[u32],
    c: &Columns,
    body: &BodyColumns,
    b: usize,
) -> Vec3 {
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let (pb, vb, rhob) = (c.pos[b], body.vel[b], c.rho[b]);
    let prb = c.press[b] / (rhob * rhob);
    let cb = sound_speed(p, rhob);
    let mut f = Vec3::ZERO;
    for (start, end) in rows(grid, cell_begin, grid.coords(pb), grid.ncells()) {
        for (a, _, r2) in hits(c.pos, start, end, pb, four_h2) {
            let dr = c.pos[a] - pb;
            let grad = dr * gradient_factor(p, q_of(r2, inv_h));
            let rhoa = c.rho[a];
            let pra = c.press[a] / (rhoa * rhoa);
            let vab = body.vel[a] - vb;
            let dvr = vab.dot(dr);
            let dvr_r2 = dvr / (r2 + p.eta2);
            let inv_rab = 1.0 / (rhoa + rhob);
            let pi = viscosity_pi(p, dvr, dvr_r2, sound_speed(p, rhoa), cb, inv_rab);
            f += grad * (p.mass * p.mass * (prb + pra + pi));
        }
    }
    f
}
