//! Particle counts asked for as `10k`, `1M` or `250000`, reached by choosing dp.

use sluice_engine::scene::{self, Resolution, Scene};

use crate::CliError;

/// Parses `10k`, `2.5M`, `100000`.
pub fn parse_count(text: &str) -> Result<u64, CliError> {
    let t = text.trim();
    let (digits, scale) = match t.char_indices().last() {
        Some((i, 'k' | 'K')) => (&t[..i], 1e3),
        Some((i, 'm' | 'M')) => (&t[..i], 1e6),
        _ => (t, 1.0),
    };
    match digits.parse::<f64>() {
        Ok(v) if v.is_finite() && v * scale >= 1.0 => Ok((v * scale).round() as u64),
        _ => Err(CliError::Usage(format!(
            "--particles: `{text}` is not a particle count (expected e.g. 10k, 1M or 250000)"
        ))),
    }
}

/// The dp whose scene has about `target` particles (fluid and boundary), found by
/// rebuilding the scene: the count goes as dp^-dim in the bulk, but walls and lattice
/// rounding make one guess a few percent off, so a few corrections follow.
pub fn dp_for(
    scene: &Scene,
    path: &std::path::Path,
    start_dp: f32,
    target: u64,
) -> Result<(f32, u64), CliError> {
    let dim = f64::from(scene.dimension);
    let count = |dp: f32| -> Result<u64, CliError> {
        let mut s = scene.clone();
        s.resolution = Resolution::Dp(dp);
        let setup = scene::build(&s, path)?;
        Ok((setup.fluid + setup.boundary) as u64)
    };
    let mut dp = start_dp;
    let mut n = count(dp)?;
    for _ in 0..4 {
        let rel = n as f64 / target as f64;
        if (rel - 1.0).abs() < 0.01 {
            break;
        }
        dp = (f64::from(dp) * rel.powf(1.0 / dim)) as f32;
        n = count(dp)?;
    }
    Ok((dp, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_with_suffixes() {
        assert_eq!(parse_count("10k").unwrap(), 10_000);
        assert_eq!(parse_count("2.5M").unwrap(), 2_500_000);
        assert_eq!(parse_count("123456").unwrap(), 123_456);
        assert!(parse_count("ten").is_err());
        assert!(parse_count("0").is_err());
        assert!(parse_count("-5k").is_err());
    }
}
