//! mDBC's no-penetration correction (`physics.no_penetration`, the `deflect` system):
//! the velocity it reflects on a known layout, and what the update makes of it.

mod common;
#[path = "common/still.rs"]
mod still;

use common::{parse, setup, shipped};
use glam::Vec3;
use sluice_engine::scene::{BoundaryKind, DensityDiffusion, DiffusionKind, Integrator, Scene};
use sluice_engine::{Kind, SimState, run_alone};
use sluice_systems::deflect::Deflect;
use sluice_systems::integrate::Integrate;
use sluice_systems::{bin::Bin, reorder::Reorder, sort::Sort, tabulate::Tabulate};
use still::{assert_no_worse, still_water};

/// A 2D tank, three-layer mDBC walls, still water 0.1 m deep (dp 0.01), with the
/// correction on; `extra` is appended to the bodies.
fn tank(extra: &str, no_penetration: bool) -> String {
    format!(
        "Scene(name: \"np\", dimension: 2, domain: (min: [-0.05, -0.05], max: [0.45, 0.4]),
        resolution: Dp(0.01), physics: (boundary: Modified, no_penetration: {no_penetration},
        shepard_every: None, xsph: None, h_swl: Some(0.1)),
        bodies: [Tank(min: [0.0, 0.0], max: [0.4, 0.35], layers: 3){extra}],
        run: (end_time: 1.0))"
    )
}

/// The neighbour list of a state as built (the ghost offsets sorted with the rest).
fn sorted(s: &mut SimState) {
    run_alone(&mut Bin::default(), s).unwrap();
    run_alone(&mut Sort::default(), s).unwrap();
    run_alone(&mut Reorder::new(true), s).unwrap();
    run_alone(&mut Tabulate::default(), s).unwrap();
}

/// The sorted index of the particle with id `id`.
fn index_of(s: &SimState, id: u32) -> usize {
    s.particles.id.iter().position(|&i| i == id).unwrap()
}

/// A lone fluid particle over the middle of the floor, whose first layer lies on the
/// tank's face (y = 0; its ghost offsets are one dp): at `gap` dp above that layer,
/// moving at `v`.
/// Closing on the layer nearer than 0.75 dp, its downward velocity is reflected
/// (delta_y = -2 v_y: DualSPHysics' factor 2 at this dp) and nothing else changes;
/// moving up, or as far as fluid rests (1 dp), it is left alone. `integrate` then gives
/// it v^n + delta on the corrected axis and moves it by that, up.
#[test]
fn a_particle_closing_on_the_floor_has_its_downward_velocity_reflected() {
    let dp = 0.01;
    let first_layer = 0.0;
    for (gap, v, reflected) in [
        (0.6, Vec3::new(0.3, -1.0, 0.0), true),
        (0.6, Vec3::new(0.3, 1.0, 0.0), false),
        (0.9, Vec3::new(0.3, -1.0, 0.0), false),
    ] {
        let at = first_layer + gap * dp;
        let text = tank(
            &format!(
                ", Points(positions: [[0.2, {at}]], velocity: Some([{}, {}]))",
                v.x, v.y
            ),
            true,
        );
        let mut s = setup(&parse(&text)).state;
        sorted(&mut s);
        let a = index_of(&s, s.particles.len() as u32 - 1);
        assert_eq!(s.particles.kind[a], Kind::FLUID);
        run_alone(&mut Deflect::default(), &mut s).unwrap();
        let delta = s.particles.deflection[a];
        let what = format!("gap {gap} dp, v {v}");
        if reflected {
            assert_eq!(delta, Vec3::new(0.0, -2.0 * v.y, 0.0), "{what}");
            let dt = 1e-4;
            s.dt = dt;
            s.particles.acc[a] = Vec3::new(1.0, -9.81, 0.0);
            let (r0, v0) = (s.particles.pos[a], s.particles.vel[a]);
            run_alone(&mut Integrate::new(false).with_deflection(true), &mut s).unwrap();
            let (r1, v1) = (s.particles.pos[a], s.particles.vel[a]);
            assert_eq!(v1.y, v0.y + delta.y, "{what}: corrected velocity");
            assert_eq!(r1.y, r0.y + v1.y * dt, "{what}: corrected displacement");
            assert!(r1.y > r0.y, "{what}: moved up");
            // The first step is an Euler step (step 0 of every `euler_every`).
            assert_eq!(
                v1.x,
                v0.x + 1.0 * dt,
                "{what}: x keeps the update's velocity"
            );
            assert_eq!(
                r1.x,
                r0.x + (v0.x * dt + 1.0 * (0.5 * dt * dt)),
                "{what}: and position"
            );
        } else {
            assert_eq!(delta, Vec3::ZERO, "{what}");
        }
    }
}

/// The shipped still-water tank with the modern scheme (mDBC, Fourtakas diffusion,
/// Symplectic), with or without the correction.
fn modern_still(dp: f32, no_penetration: bool) -> Scene {
    let mut scene = shipped("still_water.ron", dp);
    let p = &mut scene.physics;
    p.boundary = BoundaryKind::Modified;
    p.density_diffusion = Some(DensityDiffusion {
        kind: DiffusionKind::Fourtakas,
        delta: 0.1,
    });
    p.integrator = Integrator::Symplectic;
    p.no_penetration = no_penetration;
    scene
}

/// Water at rest sits one dp above the walls' first layer, out of the correction's
/// reach: still water with the correction (to 0.5 s at dp 0.02) is the run without it,
/// bit for bit (a correction that fired on water at rest, from a wrong layer or a
/// wrong distance, would change it), and so meets the still-water bars; the pipeline
/// has `deflect` only when asked.
#[test]
fn still_water_stays_as_still_with_the_correction() {
    let dp = 0.02;
    let with = modern_still(dp, true);
    let sim = common::simulation(&with);
    assert!(sim.pipeline.contains("deflect"));
    assert!(
        !common::simulation(&modern_still(dp, false))
            .pipeline
            .contains("deflect")
    );
    let reference = still_water(&modern_still(dp, false), 0.5);
    let corrected = still_water(&with, 0.5);
    println!("without {reference:?}, with {corrected:?}");
    assert_eq!(corrected.kinetic.to_bits(), reference.kinetic.to_bits());
    assert_eq!(corrected.deviation.to_bits(), reference.deviation.to_bits());
    assert_no_worse(&corrected, &reference, 1.0);
}
