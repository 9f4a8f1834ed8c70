//! The one rule that turns a particle count into a spacing, for `Resolution::Particles`
//! and for the bench's `--particles` alike.
//!
//! The count goes as dp^-dim in the bulk, but walls and lattice rounding make one guess a
//! few percent off, so the first guess (the fluid bodies' volume shared out) is corrected
//! against the lattice stage's exact counts, which cost nothing per try.

use std::path::Path;

use super::check::{self, invalid};
use super::lattice::place;
use super::model::{Body, Scene};
use crate::error::SceneError;

/// Corrections after the first guess, at most.
const CORRECTIONS: usize = 4;

/// How close to the target a count must come to stop correcting.
const TOLERANCE: f64 = 0.01;

/// The spacing at which `scene` makes about `target` particles, fluid and boundary
/// together (within 1% where four corrections reach it). The scene's own resolution is
/// ignored.
pub fn dp_for_count(scene: &Scene, path: &Path, target: u64) -> Result<f32, SceneError> {
    check::fields(scene, path)?;
    let dim = scene.dimension as usize;
    let volume: f64 = scene
        .bodies
        .iter()
        .filter(|b| matches!(b, Body::Fluid { .. }))
        .filter_map(Body::bounds)
        .map(|(min, max)| (0..dim).map(|a| (max[a] - min[a]) as f64).product::<f64>())
        .sum();
    if volume.is_nan() || volume <= 0.0 {
        return Err(invalid(
            path,
            "resolution.Particles",
            target,
            "expected the fluid bodies to have a volume to fill",
        ));
    }
    let mut dp = (volume / target as f64).powf(1.0 / dim as f64) as f32;
    if !(dp.is_finite() && dp > 0.0) {
        return Err(invalid(
            path,
            "resolution.Particles",
            target,
            format!(
                "expected a count that gives a spacing f32 can hold: {volume:e} m^{dim} \
                 of fluid over {target} particles gives dp = {dp:?}"
            ),
        ));
    }
    // A spacing the lattice refuses, or one that makes nothing, ends the corrections:
    // the stages then report what is wrong with the last spacing tried.
    for _ in 0..CORRECTIONS {
        let Ok(placement) = place(scene, path, dp) else {
            break;
        };
        let counts = placement.count(scene);
        let n = counts.fluid + counts.boundary;
        let rel = n as f64 / target as f64;
        if n == 0 || (rel - 1.0).abs() < TOLERANCE {
            break;
        }
        let next = (f64::from(dp) * rel.powf(1.0 / dim as f64)) as f32;
        if !(next.is_finite() && next > 0.0) {
            break;
        }
        dp = next;
    }
    Ok(dp)
}
