//! The number a pair formula computes with: one f32, or a vector of them, one pair per
//! lane (`sluice-systems`' vectorised loops). The formulas of `physics.rs` are written
//! once over this trait, so the scalar loop and the vector loops compute every pair with
//! the same operations in the same order: a pair's terms are bit-identical in both, and
//! only the order of the sums over pairs differs.

use std::ops::{Add, Div, Mul, Sub};

pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// `x` in every lane of a value of this kind (`self` carries the lane width, and
    /// for a vector the instruction set).
    fn splat(self, x: f32) -> Self;
    fn sqrt(self) -> Self;
    /// `then` where `self < 0`, else 0, lane by lane (a NaN lane gives 0).
    fn negative_or_zero(self, then: Self) -> Self;
    /// `self^(1/gamma)` for the Tait EOS's gamma = 7, where `self` is near 1 (the
    /// hydrostatic density ratio of a pair).
    fn root_gamma(self) -> Self;
    /// Whether |self| <= `bound` in every lane (a NaN lane is not).
    fn within(self, bound: f32) -> bool;
}

impl Real for f32 {
    #[inline(always)]
    fn splat(self, x: f32) -> f32 {
        x
    }

    #[inline(always)]
    fn sqrt(self) -> f32 {
        f32::sqrt(self)
    }

    #[inline(always)]
    fn negative_or_zero(self, then: f32) -> f32 {
        if self < 0.0 { then } else { 0.0 }
    }

    #[inline(always)]
    fn root_gamma(self) -> f32 {
        self.powf(1.0 / crate::params::GAMMA)
    }

    #[inline(always)]
    fn within(self, bound: f32) -> bool {
        self.abs() <= bound
    }
}
