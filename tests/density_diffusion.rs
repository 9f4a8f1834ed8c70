//! Density diffusion (`physics.density_diffusion`) against the 2011 scheme on still
//! water: the hydrostatic correction is what lets diffusion leave a resting tank at rest.

mod common;
#[path = "common/still.rs"]
mod still;

use common::{parse, shipped};
use sluice_engine::scene::{DensityDiffusion, DiffusionKind};
use still::{assert_no_worse, still_water};

/// Fourtakas' diffusion, delta 0.1, on the shipped still-water tank at dp 0.02 (its
/// three-layer walls) for 2 s, against the 2011 scheme on the same tank: density no
/// further from hydrostatic, no more kinetic energy at the end, and the floor's fluid at
/// hydrostatic pressure within 2% (measured: deviation 0.069 against 0.089 kg/m^3,
/// kinetic energy 4.2e-4 against 8.6e-4 J/m, floor 0.996 against 0.999).
#[test]
fn still_water_stays_hydrostatic_with_fourtakas_diffusion() {
    let end = 2.0;
    let plain = shipped("still_water.ron", 0.02);
    let mut diffused = plain.clone();
    diffused.physics.density_diffusion = Some(DensityDiffusion {
        kind: DiffusionKind::Fourtakas,
        delta: 0.1,
    });
    let base = still_water(&plain, end);
    let ddt = still_water(&diffused, end);
    println!("2011: {base:?}\nFourtakas 0.1: {ddt:?}");
    assert_no_worse(&ddt, &base, 1.0);
}

/// The option as a scene writes it, and a delta that is no diffusion coefficient refused
/// with the field named.
#[test]
fn scenes_name_the_variant_and_a_negative_delta_is_refused() {
    let text = |delta: f32| {
        format!(
            "Scene(name: \"t\", dimension: 2, domain: (min: [-0.1, -0.1], max: [1.1, 0.8]),
            resolution: Dp(0.05),
            physics: (density_diffusion: Some((kind: FourtakasFull, delta: {delta:?}))),
            bodies: [Tank(min: [0.0, 0.0], max: [1.0, 0.7]), Fluid(min: [0.0, 0.0], max: [1.0, 0.5])],
            run: (end_time: 1.0))"
        )
    };
    let scene = parse(&text(0.1));
    let expected = DensityDiffusion {
        kind: DiffusionKind::FourtakasFull,
        delta: 0.1,
    };
    assert_eq!(scene.physics.density_diffusion, Some(expected));
    let setup = common::setup(&scene);
    let p = &setup.state.params;
    assert_eq!(p.ddt_coef, 2.0 * 0.1 * p.h * p.c0);
    assert!(p.ddt_hydro > 0.0);
    assert_eq!(
        shipped("still_water.ron", 0.05).physics.density_diffusion,
        None
    );
    let bad = parse(&text(-0.1));
    let err = sluice_engine::scene::build(&bad, std::path::Path::new("test.ron"))
        .err()
        .expect("a negative delta is refused");
    assert!(
        err.to_string().contains("physics.density_diffusion.delta"),
        "{err}"
    );
}
