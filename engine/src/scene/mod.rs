//! Scenes: the RON model, loading with located errors, validation, and building the
//! particles and scene objects from a valid scene.

mod build;
mod load;
mod model;
mod validate;

pub use build::{BoundaryBody, FluidBlock, HeightProbe, PressureProbe, Setup, build};
pub use load::{load, parse};
pub use model::{
    Body, BoxSpec, Gauges, HeightGauge, Physics, PressureGauge, Resolution, Run, Scene,
};
