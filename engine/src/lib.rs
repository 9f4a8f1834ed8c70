//! The Sluice engine: the particle store, the scene model, the physics shared by every
//! backend, and the executor that runs an ordered list of systems.
//!
//! Nothing here knows which systems exist: `sluice-systems` assembles the pipeline from a
//! scene, so a new system or a new backend never touches this crate's loop.

pub mod access;
pub mod driver;
pub mod error;
pub mod field;
pub mod gpu;
pub mod grid;
pub mod output;
pub mod params;
pub mod particles;
pub mod physics;
pub mod pipeline;
pub mod scene;
pub mod simulation;
pub mod state;

pub use access::{Access, Use, View};
pub use error::{SceneError, StepError};
pub use field::Field;
pub use grid::{Grid, GridUniform};
pub use params::Params;
pub use particles::{Kind, Particles};
pub use pipeline::{
    Backend, Category, Finish, Pipeline, Schedule, Stage, System, SystemInfo, run_alone,
};
pub use simulation::Simulation;
pub use state::{Exclusion, ExclusionReason, GaugeLog, SimState};
