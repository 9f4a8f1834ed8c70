//! The lattice stage's counts, which the bench and `Resolution::Particles` rely on
//! without building, against what the build makes: every shipped scene, at its own
//! spacing and at others that move the bodies' faces on and off lattice planes.

use std::path::Path;

use sluice_engine::scene::{self, Resolution, SceneBody};

#[test]
fn the_lattice_counts_what_the_build_makes_for_every_shipped_scene() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut scenes: Vec<_> = std::fs::read_dir(&root)
        .expect("the scenes folder")
        .map(|e| e.expect("a scenes entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 5, "the shipped scenes: {scenes:?}");
    for path in scenes {
        let name = path.display();
        let base = scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let own = scene::check(&base, &path)
            .unwrap_or_else(|e| panic!("{e}"))
            .dp;
        for scale in [1.0, 1.37, 2.0, 3.1] {
            let mut s = base.clone();
            s.resolution = Resolution::Dp(own * scale);
            let counted = scene::check(&s, &path).unwrap_or_else(|e| panic!("{e}"));
            let setup = scene::build(&s, &path).unwrap_or_else(|e| panic!("{e}"));
            let what = format!("{name} at dp = {}", own * scale);
            assert_eq!(counted.fluid, setup.fluid, "{what}");
            assert_eq!(counted.boundary, setup.boundary, "{what}");
            assert_eq!(
                counted.fluid + counted.boundary,
                setup.state.particles.len(),
                "{what}"
            );
            let mut built = vec![0; s.bodies.len()];
            for b in setup.world.query::<&SceneBody>().iter() {
                built[b.index] = b.particles();
            }
            assert_eq!(counted.per_body, built, "{what}");
        }
    }
}

#[test]
fn a_particle_count_resolves_to_the_dp_the_shared_rule_gives() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/dam_break_2d.ron");
    let mut s = scene::load(&path).unwrap();
    for target in [500, 3_000, 40_000] {
        s.resolution = Resolution::Particles(target);
        let footprint = scene::check(&s, &path).unwrap();
        assert_eq!(
            footprint.dp,
            scene::dp_for_count(&s, &path, target).unwrap()
        );
        let off = (footprint.particles() as f64 / target as f64 - 1.0).abs();
        assert!(
            off < 0.01,
            "{} particles for {target}",
            footprint.particles()
        );
    }
}
