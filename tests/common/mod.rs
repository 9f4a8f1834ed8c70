//! Building simulations for the integration tests.

use std::path::{Path, PathBuf};

use sluice_engine::Simulation;
use sluice_engine::scene::{self, Resolution, Scene, Setup};

pub fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

/// A shipped scene, at resolution `dp`.
pub fn shipped(name: &str, dp: f32) -> Scene {
    let mut s = scene::load(&scene_path(name)).expect("shipped scene parses");
    s.resolution = Resolution::Dp(dp);
    s
}

pub fn parse(text: &str) -> Scene {
    scene::parse(Path::new("test.ron"), text).expect("test scene parses")
}

pub fn setup(scene: &Scene) -> Setup {
    scene::build(scene, Path::new("test.ron")).expect("test scene builds")
}

pub fn simulation(scene: &Scene) -> Simulation {
    let setup = setup(scene);
    let pipeline = sluice_systems::assemble(&setup);
    pipeline.check_order().expect("pipeline order");
    Simulation {
        state: setup.state,
        pipeline,
    }
}
