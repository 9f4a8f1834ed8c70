//! Names of what a step reads and writes, so systems can declare it.
//!
//! The executor builds each system's view from its declaration (`access.rs`), checks the
//! order of a pipeline with it, and, on a mixed pipeline, knows from it where each
//! field's current copy lives.

use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Field {
    Position,
    Velocity,
    VelocityPrev,
    Density,
    DensityPrev,
    Pressure,
    Kind,
    Id,
    CellKey,
    Order,
    CellBegin,
    Acceleration,
    DensityRate,
    ViscMax,
    MoveVelocity,
    /// r^n, saved by Symplectic's predictor for its corrector (only with Symplectic).
    PositionPrev,
    /// N_k, from a boundary particle to its ghost node (mDBC only).
    GhostOffset,
    /// The no-penetration correction of each fluid particle's velocity, per axis, that
    /// the step's update applies where it is not zero (`physics.no_penetration` only).
    Deflection,
    TimeStep,
    /// The dt Symplectic's next step takes, decided by both halves of this one (persists
    /// from step to step, and in a checkpoint).
    TimeStepNext,
    /// Interacting pairs counted this step (host only: GPU twins add to the step's
    /// counters, which the executor reads back).
    Pairs,
    /// The run's counters: dt range, clamped steps (host only).
    Stats,
    /// The log of excluded particles (host only).
    Exclusions,
    /// The gauges' time series (host only).
    Gauges,
    /// How many particles are live (host only). A system that drops particles (a
    /// reorder, after exclusions) declares it written and sets it; the executor then
    /// shortens every column to it, so no system shortens columns itself. The GPU twins
    /// read the live ranges from `cell_begin` instead, and the host learns the count
    /// from the step's readback.
    Live,
}

/// The particle columns that persist from step to step: what a reorder permutes (with
/// the cell keys it sorted by) and what the pipeline keeps between steps (with the
/// step's scalars and logs). `GhostOffset` exists only with mDBC.
pub const PARTICLE_STATE: &[Field] = &[
    Field::Position,
    Field::Velocity,
    Field::VelocityPrev,
    Field::Density,
    Field::DensityPrev,
    Field::Pressure,
    Field::Kind,
    Field::Id,
    Field::GhostOffset,
];

impl Field {
    /// 32-bit words per particle: vectors are packed `f32` triples (`Vec3`).
    pub fn words(self) -> u32 {
        match self {
            Field::Position
            | Field::Velocity
            | Field::VelocityPrev
            | Field::Acceleration
            | Field::MoveVelocity
            | Field::PositionPrev
            | Field::GhostOffset
            | Field::Deflection => 3,
            _ => 1,
        }
    }

    /// Whether the field has a GPU copy: the particle columns, the cell tables and dt do;
    /// the logs and counters live on the host alone.
    pub fn on_gpu(self) -> bool {
        !matches!(
            self,
            Field::Pairs | Field::Stats | Field::Exclusions | Field::Gauges | Field::Live
        )
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Field::Position => "pos",
            Field::Velocity => "vel",
            Field::VelocityPrev => "vel_prev",
            Field::Density => "rho",
            Field::DensityPrev => "rho_prev",
            Field::Pressure => "press",
            Field::Kind => "kind",
            Field::Id => "id",
            Field::CellKey => "key",
            Field::Order => "order",
            Field::CellBegin => "cell_begin",
            Field::Acceleration => "acc",
            Field::DensityRate => "drho",
            Field::ViscMax => "visc_max",
            Field::MoveVelocity => "vel_move",
            Field::PositionPrev => "pos_prev",
            Field::GhostOffset => "ghost",
            Field::Deflection => "deflection",
            Field::TimeStep => "dt",
            Field::TimeStepNext => "dt_next",
            Field::Pairs => "pairs",
            Field::Stats => "stats",
            Field::Exclusions => "exclusions",
            Field::Gauges => "gauges",
            Field::Live => "live",
        }
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}
