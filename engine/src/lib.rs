//! The Sluice engine: the particle store, the scene model, the physics shared by every
//! backend, and the executor that runs an ordered list of systems.
//!
//! Nothing here knows which systems exist: `sluice-systems` assembles the pipeline from a
//! scene, so a new system or a new backend never touches this crate's loop.

pub mod access;
pub mod comm;
pub mod decompose;
pub mod driver;
pub mod error;
pub mod field;
pub mod gpu;
pub mod grid;
pub mod lanes;
pub mod output;
pub mod params;
pub mod parcel;
pub mod particles;
pub mod physics;
pub mod pipeline;
pub mod real;
pub mod scene;
pub mod simulation;
pub mod state;
pub mod system;

pub use access::{Access, ColumnMut, Use, View};
pub use error::{SceneError, StepError};
pub use field::{Field, PARTICLE_STATE};
pub use grid::{Grid, GridUniform};
pub use lanes::Lanes;
pub use params::Params;
pub use particles::{Kind, Particles};
pub use pipeline::{Backend, Pipeline, Stage, run_alone};
pub use simulation::Simulation;
pub use state::{Exclusion, ExclusionReason, GaugeLog, OnDisk, SimState};
pub use system::{Category, Finish, Schedule, System, SystemInfo};
/// For `declare!`, which opens each system's span.
#[doc(hidden)]
pub use tracing;
