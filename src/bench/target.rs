//! Particle counts asked for as `10k`, `1M` or `250000`, reached by choosing dp.

use std::path::Path;

use sluice_engine::scene::{self, Resolution, Scene};

use crate::CliError;

/// `--particles`' `10k`, `2.5M` or `100000`.
pub fn parse_count(text: &str) -> Result<u64, CliError> {
    sluice_profiling::bench::parse_count(text).ok_or_else(|| {
        CliError::Usage(format!(
            "--particles: `{text}` is not a particle count (expected e.g. 10k, 1M or 250000)"
        ))
    })
}

/// The dp at which the scene has about `target` particles (fluid and boundary), and the
/// count it has there: the loader's rule for `Resolution::Particles`, so that a bench
/// case and a scene asking for the same count run at the same dp. The lattice stage
/// counts without building.
pub fn dp_for(scene: &Scene, path: &Path, target: u64) -> Result<(f32, usize), CliError> {
    let mut s = scene.clone();
    s.resolution = Resolution::Particles(target);
    // The resolution is the bench's, not the file's: an error there has no position.
    let footprint = scene::check(&s, path).map_err(|e| e.located(&["resolution"]))?;
    Ok((footprint.dp, footprint.particles()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(name: &str) -> (Scene, std::path::PathBuf) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name);
        (scene::load(&path).expect("a shipped scene loads"), path)
    }

    #[test]
    fn the_bench_and_the_loader_pick_the_same_dp_for_a_count() {
        for (name, target) in [
            ("dam_break_2d.ron", 2_000),
            ("still_water.ron", 5_000),
            ("spheric_test2.ron", 20_000),
        ] {
            let (scene, path) = shipped(name);
            let (dp, count) = dp_for(&scene, &path, target).unwrap();
            let mut asked = scene.clone();
            asked.resolution = Resolution::Particles(target);
            let setup = scene::build(&asked, &path).unwrap();
            assert_eq!(setup.state.params.dp, dp, "{name} at {target}");
            assert_eq!(setup.fluid + setup.boundary, count, "{name} at {target}");
            let off = (count as f64 / target as f64 - 1.0).abs();
            assert!(off < 0.05, "{name}: {count} particles for {target}");
        }
    }
}
