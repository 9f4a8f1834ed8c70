//! Bodies as boxes of lattice indices, and the rule that says which body owns a point.
//!
//! Particles sit on one global lattice of spacing dp (points i * dp), as DualSPHysics'
//! case generator places them. A lattice point belongs to at most one body: boundary
//! bodies take precedence over fluid, and earlier bodies over later ones.

use glam::Vec3;

use crate::scene::model::Body;

/// A box in lattice indices (inclusive). In 2D the third axis is 0..=0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    pub lo: [i64; 3],
    pub hi: [i64; 3],
}

impl Lattice {
    /// No point at all (lo above hi on every axis).
    pub const EMPTY: Lattice = Lattice {
        lo: [0; 3],
        hi: [-1; 3],
    };

    pub fn new(min: Vec3, max: Vec3, dp: f32, dim: usize) -> Lattice {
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
    pub fn points(&self) -> u128 {
        (0..3)
            .map(|a| (self.hi[a] - self.lo[a] + 1).max(0) as u128)
            .product()
    }

    pub fn contains(&self, p: [i64; 3]) -> bool {
        (0..3).all(|a| p[a] >= self.lo[a] && p[a] <= self.hi[a])
    }

    fn strictly_inside(&self, p: [i64; 3], dim: usize) -> bool {
        (0..dim).all(|a| p[a] > self.lo[a] && p[a] < self.hi[a])
    }

    /// Every point, x fastest: the order particles are made in.
    pub fn for_each(&self, mut f: impl FnMut([i64; 3])) {
        for k in self.lo[2]..=self.hi[2] {
            for j in self.lo[1]..=self.hi[1] {
                for i in self.lo[0]..=self.hi[0] {
                    f([i, j, k]);
                }
            }
        }
    }
}

/// What a body is, as the lattice and the scene's entities see it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Fluid,
    Tank,
    Solid,
    /// Particles at given points, off the lattice: the body owns no lattice point.
    Points,
}

impl Shape {
    pub fn of(body: &Body) -> Shape {
        match body {
            Body::Fluid { .. } => Shape::Fluid,
            Body::Tank { .. } => Shape::Tank,
            Body::Solid { .. } => Shape::Solid,
            Body::Points { .. } => Shape::Points,
        }
    }

    pub fn is_boundary(self) -> bool {
        matches!(self, Shape::Tank | Shape::Solid)
    }
}

/// A body on the lattice.
#[derive(Clone, Debug)]
pub struct Placed {
    pub shape: Shape,
    /// The box the scene gives.
    pub lattice: Lattice,
    /// The box with the walls' extra layers (a tank's go outwards, a solid's inwards):
    /// every point the body may own lies in it.
    pub outer: Lattice,
    layers: i64,
}

impl Placed {
    pub fn new(shape: Shape, lattice: Lattice, layers: u32, dim: usize) -> Placed {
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

    /// The indices along axis `a` where one of this body's tests (`is_wall`, `contains`,
    /// `strictly_inside`) changes its answer: each is the first index of a new answer.
    /// Between two of them, of every body, the owner of a point cannot change.
    pub fn breaks(&self, a: usize) -> [i64; 8] {
        let (l, o, n) = (&self.lattice, &self.outer, self.layers);
        [
            o.lo[a],
            o.hi[a] + 1,
            l.lo[a],
            l.hi[a] + 1,
            l.lo[a] + 1,
            l.hi[a],
            l.lo[a] + n,
            l.hi[a] - n + 1,
        ]
    }
}

/// Which body owns a lattice point, if any.
pub fn owner(placed: &[Placed], p: [i64; 3], dim: usize) -> Option<usize> {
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
}
