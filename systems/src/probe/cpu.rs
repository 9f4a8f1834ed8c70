use glam::Vec3;
use sluice_engine::physics::kernel;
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
