//! The numbers a shader writes as `const` declarations that mirror Rust constants (a
//! threshold of the CPU twin, a workgroup's tile, a particle kind, a series'
//! coefficients), declared beside the Rust ones (`CONSTANTS`) so that a naga test holds
//! the shader's value to them: a `const` travels in no buffer, so a threshold changed on
//! one side would part the twins by a rounding-sized amount that only a parity test at
//! the right particle would see.

use crate::particles::Kind;
use crate::physics::{ROOT_SERIES, ROOT_SERIES_REACH};

/// A shader's `const`, by its name in the shader, and the value it must hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constant {
    /// An `f32`, or an `array<f32, N>` (one value each).
    F32(&'static str, &'static [f32]),
    U32(&'static str, u32),
}

impl Constant {
    pub fn name(&self) -> &'static str {
        match self {
            Constant::F32(name, _) | Constant::U32(name, _) => name,
        }
    }
}

/// The constants of `shaders/common/params.wgsl` and `shaders/common/physics.wgsl`.
pub const CONSTANTS: &[Constant] = &[
    Constant::U32("KIND_BOUNDARY", Kind::BOUNDARY.0),
    Constant::U32("KIND_FLUID", Kind::FLUID.0),
    Constant::U32("KIND_EXCLUDED", Kind::EXCLUDED.0),
    Constant::F32("ROOT_SERIES_REACH", &[ROOT_SERIES_REACH]),
    Constant::F32("ROOT_SERIES", &ROOT_SERIES),
];
