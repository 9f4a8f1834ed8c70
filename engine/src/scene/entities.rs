//! The scene's entities besides the particles, as the `hecs::World` of a `Setup` holds
//! them: each body with its geometry, and the probes. Systems and observers query them;
//! nothing is stored here that none of them reads.

use std::ops::Range;

use glam::Vec3;

use super::lattice::Shape;

/// A body of the scene: its box, its walls' faces and the particles it made.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneBody {
    /// Its place in the scene's `bodies`.
    pub index: usize,
    pub shape: Shape,
    /// The box the scene gives, (min, max); a `Points` body's is the box around its
    /// points.
    pub bounds: (Vec3, Vec3),
    /// The ids of its particles (ids follow a particle through every sort).
    pub ids: Range<u32>,
    /// The faces its wall particles line, each with the normal that points into the
    /// fluid: what a boundary condition that mirrors the fluid across a wall needs.
    /// None for a fluid body, nor a solid's face that rests against another wall
    /// (`rests_against`).
    pub faces: Vec<Face>,
}

/// A flat rectangle of a body's box: `min` and `max` agree on the axis of `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Face {
    pub min: Vec3,
    pub max: Vec3,
    /// Unit normal, pointing to where the fluid is.
    pub normal: Vec3,
}

impl SceneBody {
    pub fn particles(&self) -> usize {
        (self.ids.end - self.ids.start) as usize
    }
}

/// The faces of a wall body's box that its particles line: a tank's floor and side
/// walls (its top is open) with normals inwards, every face of a solid with normals
/// outwards.
pub fn faces(shape: Shape, min: Vec3, max: Vec3, dim: usize) -> Vec<Face> {
    let up = dim - 1;
    let face = |a: usize, at_max: bool, inwards: bool| {
        let (mut lo, mut hi) = (min, max);
        if at_max {
            lo[a] = max[a];
        } else {
            hi[a] = min[a];
        }
        let mut normal = Vec3::ZERO;
        normal[a] = if at_max == inwards { -1.0 } else { 1.0 };
        Face {
            min: lo,
            max: hi,
            normal,
        }
    };
    match shape {
        Shape::Fluid | Shape::Points => Vec::new(),
        Shape::Tank => std::iter::once(face(up, false, true))
            .chain((0..up).flat_map(|a| [face(a, false, true), face(a, true, true)]))
            .collect(),
        Shape::Solid => (0..dim)
            .flat_map(|a| [face(a, false, false), face(a, true, false)])
            .collect(),
    }
}

/// Whether a solid's face rests against another wall body, `walls` (shape and box of
/// each other boundary body): a box standing on a tank's floor, or against a side wall
/// or another solid. The side beyond the face, `gap` past its middle, is then that
/// body's wall, so no fluid reaches the face and it has no interface to mirror across.
/// Mirrored there anyway, a particle near the face finds no fluid at its ghost node and
/// falls back to rho0, zero pressure, beside the face that takes the impact: on SPHERIC
/// Test 2 the box's bottom rows mirrored into the floor, and P1, 0.021 m up, read a
/// third of the fluid's pressure on the 2D slice.
pub fn rests_against(face: &Face, walls: &[(Shape, Vec3, Vec3)], dim: usize, gap: f32) -> bool {
    let beyond = 0.5 * (face.min + face.max) + gap * face.normal;
    let up = dim - 1;
    walls.iter().any(|&(shape, min, max)| match shape {
        // A tank's walls are outside its box, all but the open top.
        Shape::Tank => (0..dim).any(|a| beyond[a] < min[a] || (a != up && beyond[a] > max[a])),
        Shape::Solid => (0..dim).all(|a| beyond[a] > min[a] && beyond[a] < max[a]),
        Shape::Fluid | Shape::Points => false,
    })
}

/// N_k of a wall particle at `r` (mDBC): from it to its ghost node, the mirror of the
/// particle through the nearest point of the wall's interface, the surface half a
/// spacing beyond the wall's fluid-side layer. `layer_faces` are the faces (`faces`) of
/// the box of that layer, the body's lattice box; the wall is `layers` deep behind each.
///
/// A particle lies in a face's wall when it is behind the face's plane by less than the
/// wall's depth; `d_f` is then its distance to that face's interface, and
/// `N_k = sum_f 2 d_f n_f` over the faces whose interface is nearest. Of two opposite
/// faces (a solid thinner than two walls) only the nearer counts. Behind none: zero,
/// and the particle stays a dynamic one.
///
/// Which faces are nearest follows from the wall's side of the interface. A tank's
/// walls lie outside the fluid's box, so a particle behind two or three faces (at an
/// edge or a corner, whose normals are orthogonal) is nearest the edge or corner point
/// of the interfaces, and the sum mirrors it through that point, along the bisector:
/// the ghost lies in the fluid's corner, as far from both walls as the particle is
/// behind them. A solid's walls lie inside its box, which is convex, so the nearest
/// interface point is on the face it is least behind: it mirrors across that face
/// alone, and through the edge or corner point only when it is as far behind two or
/// three faces (on the diagonal). Summing every face there instead would give each
/// face particle within a wall's depth of an edge a ghost on the edge's diagonal, whose
/// direction is not the face's normal: on SPHERIC Test 2's box, four spacings wide at dp
/// 0.04, almost every particle (docs/validation.md, "Fluid inside mDBC walls").
pub fn ghost_offset(shape: Shape, layer_faces: &[Face], layers: u32, dp: f32, r: Vec3) -> Vec3 {
    // Behind the plane by 0, dp, ... (layers - 1) dp; a quarter spacing of slack for
    // rounding.
    let slack = 0.25 * dp;
    let (lo, hi) = (-slack, layers as f32 * dp - slack);
    let mut nearest: [Option<(f32, Vec3)>; 3] = [None; 3];
    for f in layer_faces {
        let behind = (f.min - r).dot(f.normal);
        if !(behind > lo && behind < hi) {
            continue;
        }
        let axis = f.normal.abs().max_position();
        if nearest[axis].is_none_or(|(b, _)| behind < b) {
            nearest[axis] = Some((behind, f.normal));
        }
    }
    let least = match shape {
        Shape::Solid => nearest
            .iter()
            .flatten()
            .map(|&(b, _)| b)
            .fold(f32::MAX, f32::min),
        _ => f32::MAX,
    };
    nearest
        .iter()
        .flatten()
        .filter(|&&(behind, _)| behind < least + slack)
        .map(|&(behind, n)| 2.0 * (behind + 0.5 * dp) * n)
        .sum()
}

/// A water-height probe: a vertical scan at `at` from `from` up.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightProbe {
    pub name: String,
    /// A point of the vertical line; its vertical coordinate is where the scan starts.
    pub at: Vec3,
}

/// A wall pressure sensor.
#[derive(Clone, Debug, PartialEq)]
pub struct PressureProbe {
    pub name: String,
    pub at: Vec3,
    /// The fluid-side point, off the wall along its normal.
    pub fluid_at: Vec3,
}

/// A force gauge: the body whose particles carry the ids `ids`.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceProbe {
    pub name: String,
    pub ids: Range<u32>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-layer 2D tank on the lattice [0, 1] x [0, 1] at dp 0.1, and a three-layer
    /// 3D one, as `build` makes their wall particles' offsets.
    fn tank_offset(dim: usize, layers: u32, r: Vec3) -> Vec3 {
        let max = if dim == 2 {
            Vec3::new(1.0, 1.0, 0.0)
        } else {
            Vec3::ONE
        };
        ghost_offset(
            Shape::Tank,
            &faces(Shape::Tank, Vec3::ZERO, max, dim),
            layers,
            0.1,
            r,
        )
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    #[test]
    fn floor_and_wall_particles_mirror_across_the_interface_half_a_spacing_out() {
        // Floor: the interface is at y = 0.05; a particle at y = 0 mirrors to y = 0.1,
        // one two layers down (y = -0.1) to y = 0.2.
        let floor = tank_offset(2, 1, Vec3::new(0.5, 0.0, 0.0));
        assert!(close(floor, Vec3::new(0.0, 0.1, 0.0)), "{floor}");
        let deep = tank_offset(2, 3, Vec3::new(0.5, -0.1, 0.0));
        assert!(close(deep, Vec3::new(0.0, 0.3, 0.0)), "{deep}");
        // Side walls, inwards from either side.
        let left = tank_offset(2, 1, Vec3::new(0.0, 0.4, 0.0));
        assert!(close(left, Vec3::new(0.1, 0.0, 0.0)), "{left}");
        let right = tank_offset(2, 3, Vec3::new(1.2, 0.4, 0.0));
        assert!(close(right, Vec3::new(-0.5, 0.0, 0.0)), "{right}");
        // The ghost is as far past the interface as the particle is behind it.
        let r = Vec3::new(1.2, 0.4, 0.0);
        let interface = 0.95;
        assert!(((r + right).x - interface - (interface - r.x)).abs() < 1e-6);
    }

    #[test]
    fn edge_and_corner_particles_mirror_through_the_corner_point() {
        // 2D, the floor's left corner at (0, 0): the interfaces meet at (0.05, 0.05)
        // and the ghost is the particle's image through that point, on the diagonal.
        let corner = tank_offset(2, 1, Vec3::ZERO);
        assert!(close(corner, Vec3::new(0.1, 0.1, 0.0)), "{corner}");
        // Off the diagonal, in a three-layer wall: through the same point.
        let r = Vec3::new(-0.2, -0.1, 0.0);
        let g = r + tank_offset(2, 3, r);
        assert!(close(g, Vec3::new(0.3, 0.2, 0.0)), "{g}");
        assert!(close((r + g) / 2.0, Vec3::new(0.05, 0.05, 0.0)));
        // 3D: a floor edge and a floor corner.
        let edge = tank_offset(3, 1, Vec3::new(0.5, 0.0, 0.0));
        assert!(close(edge, Vec3::new(0.0, 0.1, 0.1)), "{edge}");
        let corner = tank_offset(3, 1, Vec3::new(1.0, 1.0, 0.0));
        assert!(close(corner, Vec3::new(-0.1, -0.1, 0.1)), "{corner}");
        // A vertical edge of the side walls, above the floor.
        let side = tank_offset(3, 1, Vec3::new(0.0, 1.0, 0.5));
        assert!(close(side, Vec3::new(0.1, -0.1, 0.0)), "{side}");
    }

    #[test]
    fn solid_particles_mirror_outwards_and_inner_ones_stay_dynamic() {
        let (min, max) = (Vec3::new(0.2, 0.2, 0.0), Vec3::new(0.6, 0.5, 0.0));
        let f = faces(Shape::Solid, min, max, 2);
        let off = |r: Vec3, layers| ghost_offset(Shape::Solid, &f, layers, 0.1, r);
        let top = off(Vec3::new(0.4, 0.5, 0.0), 1);
        assert!(close(top, Vec3::new(0.0, 0.1, 0.0)), "{top}");
        let corner = off(Vec3::new(0.2, 0.2, 0.0), 1);
        assert!(close(corner, Vec3::new(-0.1, -0.1, 0.0)), "{corner}");
        // Two layers in from the left face, one layer deep: inside the solid, no wall.
        assert_eq!(off(Vec3::new(0.4, 0.3, 0.0), 1), Vec3::ZERO);
        // With two layers it is in the bottom's second layer.
        let second = off(Vec3::new(0.4, 0.3, 0.0), 2);
        assert!(close(second, Vec3::new(0.0, -0.3, 0.0)), "{second}");
    }

    #[test]
    fn solid_particles_near_an_edge_mirror_across_their_nearest_face() {
        let (min, max) = (Vec3::new(0.2, 0.2, 0.0), Vec3::new(0.6, 0.5, 0.0));
        let f = faces(Shape::Solid, min, max, 2);
        let off = |r: Vec3| ghost_offset(Shape::Solid, &f, 3, 0.1, r);
        // On the right face, a spacing below the top: within the top's wall, but the
        // right face's interface is nearer. A tank would take both (through the edge).
        let face = off(Vec3::new(0.6, 0.4, 0.0));
        assert!(close(face, Vec3::new(0.1, 0.0, 0.0)), "{face}");
        let both = ghost_offset(Shape::Tank, &f, 3, 0.1, Vec3::new(0.6, 0.4, 0.0));
        assert!(close(both, Vec3::new(0.1, 0.3, 0.0)), "{both}");
        // A spacing behind both: on the diagonal, through the edge point (0.65, 0.55).
        let r = Vec3::new(0.5, 0.4, 0.0);
        let diagonal = off(r);
        assert!(close(diagonal, Vec3::new(0.3, 0.3, 0.0)), "{diagonal}");
        assert!(close(r + diagonal / 2.0, Vec3::new(0.65, 0.55, 0.0)));
        // A spacing behind the bottom, two behind the other three: the bottom's.
        let bottom = off(Vec3::new(0.4, 0.3, 0.0));
        assert!(close(bottom, Vec3::new(0.0, -0.3, 0.0)), "{bottom}");
    }

    #[test]
    fn a_solid_face_against_another_wall_is_no_interface() {
        let tank = (Shape::Tank, Vec3::ZERO, Vec3::new(2.0, 1.0, 0.0));
        let resting = |min: Vec3, max: Vec3, walls: &[(Shape, Vec3, Vec3)]| -> Vec<bool> {
            faces(Shape::Solid, min, max, 2)
                .iter()
                .map(|f| rests_against(f, walls, 2, 0.05))
                .collect()
        };
        // Faces in order: left, right, bottom, top.
        let on_floor = (Vec3::new(0.4, 0.0, 0.0), Vec3::new(0.8, 0.3, 0.0));
        assert_eq!(
            resting(on_floor.0, on_floor.1, &[tank]),
            [false, false, true, false]
        );
        let on_side = (Vec3::new(1.8, 0.3, 0.0), Vec3::new(2.0, 0.5, 0.0));
        assert_eq!(
            resting(on_side.0, on_side.1, &[tank]),
            [false, true, false, false]
        );
        // Out of the tank's open top: still wet, as splashes reach it.
        let above = (Vec3::new(0.9, 0.9, 0.0), Vec3::new(1.1, 1.2, 0.0));
        assert_eq!(resting(above.0, above.1, &[tank]), [false; 4]);
        // On another solid.
        let base = (Shape::Solid, on_floor.0, on_floor.1);
        let stacked = (Vec3::new(0.5, 0.3, 0.0), Vec3::new(0.7, 0.4, 0.0));
        assert_eq!(
            resting(stacked.0, stacked.1, &[base]),
            [false, false, true, false]
        );

        // The box on the floor at dp 0.1, its fluid-side layer at 0.45..0.75 x
        // 0.05..0.25: the particle in its front-bottom corner mirrors across the front
        // face alone, into the fluid, and not through the corner into the floor.
        let layer: Vec<Face> = faces(
            Shape::Solid,
            Vec3::new(0.45, 0.05, 0.0),
            Vec3::new(0.75, 0.25, 0.0),
            2,
        );
        let corner = Vec3::new(0.75, 0.05, 0.0);
        let into_floor = ghost_offset(Shape::Solid, &layer, 3, 0.1, corner);
        assert!(close(into_floor, Vec3::new(0.1, -0.1, 0.0)), "{into_floor}");
        let wet: Vec<Face> = layer
            .iter()
            .zip(resting(on_floor.0, on_floor.1, &[tank]))
            .filter(|&(_, rests)| !rests)
            .map(|(&f, _)| f)
            .collect();
        let front = ghost_offset(Shape::Solid, &wet, 3, 0.1, corner);
        assert!(close(front, Vec3::new(0.1, 0.0, 0.0)), "{front}");
        // A spacing in from the front, on the bottom row: the front's second layer.
        let second = ghost_offset(Shape::Solid, &wet, 3, 0.1, Vec3::new(0.65, 0.05, 0.0));
        assert!(close(second, Vec3::new(0.3, 0.0, 0.0)), "{second}");
    }

    #[test]
    fn tank_faces_point_into_the_tank_and_leave_the_top_open() {
        let (min, max) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 0.0));
        let f = faces(Shape::Tank, min, max, 2);
        assert_eq!(f.len(), 3, "{f:?}");
        let floor = f[0];
        assert_eq!(floor.normal, Vec3::Y);
        assert_eq!((floor.min.y, floor.max.y), (0.0, 0.0));
        assert_eq!(f[1].normal, Vec3::X);
        assert_eq!((f[1].min.x, f[1].max.x), (0.0, 0.0));
        assert_eq!(f[2].normal, -Vec3::X);
        assert_eq!((f[2].min.x, f[2].max.x), (2.0, 2.0));
        assert!(
            f.iter().all(|f| f.normal.y >= 0.0),
            "no face on the open top"
        );
    }

    #[test]
    fn solid_faces_point_out_of_the_box_on_every_side() {
        let (min, max) = (Vec3::ZERO, Vec3::ONE);
        let f = faces(Shape::Solid, min, max, 3);
        assert_eq!(f.len(), 6);
        let centre = Vec3::splat(0.5);
        for face in &f {
            let mid = (face.min + face.max) / 2.0;
            assert!(
                (mid - centre).dot(face.normal) > 0.0,
                "{face:?} points inwards"
            );
        }
        assert!(faces(Shape::Fluid, min, max, 3).is_empty());
    }
}
