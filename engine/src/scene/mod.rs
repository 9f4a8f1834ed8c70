//! Scenes: the RON model and its loading with located errors, then building in stages:
//! check the fields, derive the geometry, place the bodies on the lattice and count
//! their particles, derive the physics, and build (allocate and fill).

mod build;
mod check;
mod derive;
mod entities;
mod lattice;
mod load;
pub mod memory;
mod model;
mod resolution;
mod stages;

pub use build::{Setup, build};
pub use check::{MAX_CELLS, MAX_LATTICE_POINTS};
pub use entities::{Face, ForceProbe, HeightProbe, PressureProbe, SceneBody};
pub use lattice::Shape;
pub use load::{load, parse};
pub use model::{
    Body, BoundaryKind, BoxSpec, DensityDiffusion, DiffusionKind, EulerEvery, Gauges, HeightGauge,
    Integrator, Physics, PressureGauge, Resolution, Run, Scene,
};
pub use resolution::dp_for_count;
pub use stages::{Footprint, check};
