//! Names of the particle fields, so systems can declare what they read and write.
//!
//! The executor uses the declarations to check the order of a pipeline and, once systems
//! run on more than one device, to know where each field's current copy lives.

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
    TimeStep,
}

impl Field {
    /// 32-bit words per particle: vectors are packed `f32` triples (`Vec3`).
    pub fn words(self) -> u32 {
        match self {
            Field::Position
            | Field::Velocity
            | Field::VelocityPrev
            | Field::Acceleration
            | Field::MoveVelocity => 3,
            _ => 1,
        }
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
            Field::TimeStep => "dt",
        }
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}
