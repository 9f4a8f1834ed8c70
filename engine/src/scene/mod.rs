//! Scenes: the RON model, loading with located errors, validation, and building the
//! particles and scene objects from a valid scene.

mod build;
mod load;
mod model;
mod validate;

pub use build::{
    BoundaryBody, FluidBlock, Footprint, HeightProbe, MAX_CELLS, MAX_LATTICE_POINTS, PressureProbe,
    Setup, build, check,
};
pub use load::{load, parse};
pub use model::{
    Body, BoxSpec, Gauges, HeightGauge, Physics, PressureGauge, Resolution, Run, Scene,
};
