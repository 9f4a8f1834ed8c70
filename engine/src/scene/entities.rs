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
    /// None for a fluid body.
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

#[cfg(test)]
mod tests {
    use super::*;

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
