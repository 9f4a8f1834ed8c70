//! The lattice stage: which body owns which lattice point, and how many particles each
//! body makes.

mod boxes;
mod count;

pub use boxes::Shape;
pub(super) use boxes::owner;
pub use count::Counts;
pub(super) use count::{Placement, place, points_of};
