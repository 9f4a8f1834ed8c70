//! Whole-run physics: conservation, the hydrostatic tank, walls that hold,
//! reproducibility, and mixed CPU/GPU pipelines against the all-CPU one (on a real
//! adapter, lavapipe in CI; without one the GPU test prints a SKIPPED line, unless
//! SLUICE_REQUIRE_GPU is set, which makes "no adapter" a failure).

mod common;
#[path = "common/momentum.rs"]
mod momentum;

use common::{shipped, simulation};
use glam::Vec3;
use momentum::{momentum, stirred_blob};
use sluice_engine::{Kind, Lanes};

/// A 2D blob of fluid with no gravity and no walls, stirred by a velocity field.
fn free_blob() -> sluice_engine::Simulation {
    stirred_blob(0.02, "", "")
}

#[test]
fn linear_momentum_is_conserved_without_gravity_or_walls() {
    let mut sim = free_blob();
    let (start, scale) = momentum(&sim);
    for _ in 0..400 {
        sim.step().unwrap();
    }
    assert!(sim.state.exclusions.is_empty());
    let (end, _) = momentum(&sim);
    let drift = (end - start).length() / scale;
    assert!(
        drift < 1e-5,
        "momentum drifted by {drift} of sum m|v|: {start} -> {end}"
    );
    // It really moved: the test would not notice a frozen simulation otherwise.
    let moved = sim
        .state
        .particles
        .vel
        .iter()
        .zip(0..)
        .any(|(v, _)| v.length() > 0.01);
    assert!(moved && sim.state.time > 0.005, "t = {}", sim.state.time);
}

#[test]
fn dam_break_conserves_fluid_mass_and_no_fluid_crosses_a_wall() {
    let mut sim = simulation(&shipped("dam_break_2d.ron", 0.01));
    let fluid0 = sim.state.particles.count(Kind::FLUID);
    let mass0 = fluid0 as f64 * sim.state.params.mass as f64;
    let mut ids0: Vec<u32> = sim.state.particles.id.clone();
    ids0.sort_unstable();
    let (mut max_x, mut max_speed) = (0.0f32, 0.0f32);
    while sim.state.time < 1.0 {
        sim.step().unwrap();
        if !sim.state.step.is_multiple_of(20) {
            continue;
        }
        let p = &sim.state.particles;
        for i in 0..p.len() {
            if p.kind[i] == Kind::FLUID {
                let r = p.pos[i];
                assert!(
                    r.x > 0.0 && r.x < 1.6 && r.y > 0.0,
                    "t = {}: fluid particle {} at {r} is outside the tank walls",
                    sim.state.time,
                    p.id[i]
                );
                max_x = max_x.max(r.x);
                max_speed = max_speed.max(p.vel[i].length());
            }
        }
    }
    let p = &sim.state.particles;
    assert!(
        sim.state.exclusions.is_empty(),
        "{:?}",
        sim.state.exclusions.first()
    );
    let mass = p.count(Kind::FLUID) as f64 * sim.state.params.mass as f64;
    assert_eq!(mass, mass0);
    let mut ids: Vec<u32> = p.id.clone();
    ids.sort_unstable();
    assert_eq!(ids, ids0, "particles lost or duplicated");
    // The front reached the far wall (x = 1.6 m; 2 sqrt(g H) ~ 3.4 m/s), so the walls
    // were tested.
    assert!(max_x > 1.5, "front only reached x = {max_x}");
    assert!(max_speed > 2.0, "largest speed {max_speed}");
}

#[test]
fn still_water_stays_still_with_hydrostatic_pressure() {
    let mut sim = simulation(&shipped("still_water.ron", 0.02));
    let g = 9.81f32;
    let h = 0.5f32; // the highest fluid particle above the floor at y = 0
    let bound = 0.02 * (g * h).sqrt();
    let mut worst = 0.0f32;
    while sim.state.time < 1.2 {
        sim.step().unwrap();
        let p = &sim.state.particles;
        for i in 0..p.len() {
            if p.kind[i] == Kind::FLUID {
                worst = worst.max(p.vel[i].length());
            }
        }
    }
    assert!(
        worst < bound,
        "largest fluid speed {worst} m/s >= 2% of sqrt(gH) = {bound}"
    );
    // Bottom pressure: the fluid layer on the floor, away from the side walls, against
    // rho0 g (H - y) at its height. (The floor's own particles read higher: dynamic
    // boundary particles are compressed beyond hydrostatic to hold the fluid off.)
    let p = &sim.state.particles;
    let dp = sim.state.params.dp;
    let bottom: Vec<usize> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::FLUID && p.pos[i].y < 1.5 * dp)
        .filter(|&i| p.pos[i].x > 0.25 && p.pos[i].x < 0.75)
        .collect();
    assert!(bottom.len() >= 20, "only {} bottom particles", bottom.len());
    let n = bottom.len() as f32;
    let mean_p = bottom.iter().map(|&i| p.press[i]).sum::<f32>() / n;
    let mean_y = bottom.iter().map(|&i| p.pos[i].y).sum::<f32>() / n;
    let expected = sim.state.params.rho0 * g * (h - mean_y);
    let err = (mean_p / expected - 1.0).abs();
    assert!(
        err < 0.05,
        "bottom pressure {mean_p} Pa at y = {mean_y} vs rho0 g (H - y) = {expected} Pa ({err:.3})"
    );
    assert!(sim.state.exclusions.is_empty());
}

/// Every column of the final state, as bits.
fn fingerprint(sim: &sluice_engine::Simulation) -> Vec<u32> {
    let p = &sim.state.particles;
    let mut bits: Vec<u32> = Vec::new();
    bits.extend(bytemuck_floats(&p.pos));
    bits.extend(bytemuck_floats(&p.vel));
    bits.extend(p.rho.iter().map(|x| x.to_bits()));
    bits.extend(p.press.iter().map(|x| x.to_bits()));
    bits.extend(&p.id);
    bits.push(sim.state.dt.to_bits());
    bits.extend(sim.state.time.to_bits().to_le_bytes().map(u32::from));
    bits
}

fn bytemuck_floats(v: &[Vec3]) -> Vec<u32> {
    v.iter()
        .flat_map(|x| x.to_array().map(f32::to_bits))
        .collect()
}

/// At every lane width this CPU has: a particle's sums are in an order fixed by the
/// data and the lane width, never by how the particles are shared among threads.
#[test]
fn runs_are_bit_identical_run_after_run_and_across_thread_counts() {
    let scene = shipped("dam_break_2d.ron", 0.01);
    let run = |threads, lanes| {
        with_threads(threads, || {
            let mut sim = simulation(&scene);
            sim.state.lanes = lanes;
            // Past several Shepard filters and Euler steps, well into the collapse.
            for _ in 0..600 {
                sim.step().unwrap();
            }
            fingerprint(&sim)
        })
    };
    for lanes in Lanes::on_this_cpu() {
        let one = run(1, lanes);
        assert_eq!(one, run(1, lanes), "{lanes}: two 1-thread runs differ");
        assert_eq!(one, run(2, lanes), "{lanes}: 1 and 2 threads differ");
        if lanes == Lanes::best() {
            assert_eq!(one, run(3, lanes), "{lanes}: 1 and 3 threads differ");
        }
    }
}

/// A run's state does not depend on the order its particles are stored in: the sort
/// puts a cell's particles in id order, so each particle meets its neighbours, and sums
/// their terms, in the same order whatever order the columns came in. A rank of a
/// distributed run, whose columns hold its own particles and a halo in an order of its
/// own, relies on it. Both schemes, every column of the scene reversed before the first
/// step.
#[test]
fn results_do_not_depend_on_the_order_particles_are_stored_in() {
    for (name, dp, steps) in [
        ("dam_break_2d.ron", 0.01, 300),
        ("spheric_test2_2d_modern.ron", 0.02, 150),
    ] {
        let scene = shipped(name, dp);
        let run = |reversed: bool| {
            let mut sim = simulation(&scene);
            if reversed {
                let p = &mut sim.state.particles;
                p.pos.reverse();
                p.vel.reverse();
                p.vel_prev.reverse();
                p.rho.reverse();
                p.rho_prev.reverse();
                p.press.reverse();
                p.kind.reverse();
                p.id.reverse();
                p.key.reverse();
                p.ghost.reverse();
            }
            for _ in 0..steps {
                sim.step().unwrap();
            }
            fingerprint(&sim)
        };
        assert!(
            run(false) == run(true),
            "{name}: reversing the columns changed the run"
        );
    }
}

#[test]
fn a_nan_stops_the_run_naming_the_particle_field_and_step() {
    let mut sim = simulation(&shipped("dam_break_2d.ron", 0.01));
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let p = &mut sim.state.particles;
    let i = (0..p.len()).find(|&i| p.kind[i] == Kind::FLUID).unwrap() + 100;
    let id = p.id[i];
    p.vel[i].x = f32::NAN;
    let err = sim.step().unwrap_err();
    match &err {
        sluice_engine::StepError::NonFinite {
            step,
            id: got,
            field,
            ..
        } => {
            assert_eq!(
                (*step, *got, *field),
                (50, id, sluice_engine::Field::Velocity),
                "{err}"
            );
        }
        other => panic!("expected a non-finite diagnosis, got {other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains(&format!("particle {id}")) && text.contains("step 50"),
        "{text}"
    );
}

/// Runs `f` on a rayon pool of `threads` threads.
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(f)
}

/// One-layer walls hold without the Shepard filter: SPHERIC Test 2 at dp 0.05 (one-layer
/// tank and box, 9,808 particles) loses fluid through the walls after the impacts with
/// the filter on (160 particles by 6 s, the first near t = 3.7 s), and none over the
/// 6 s with it off, as DualSPHysics 5.4, which has no such filter, loses none. The
/// filter re-normalises a wall-side particle's density over its fluid neighbours only,
/// dropping what its wall pairs added through continuity, and with it part of the
/// pressure that holds it off a wall with nothing behind it.
#[test]
fn one_layer_walls_hold_without_the_shepard_filter() {
    let mut filtered = simulation(&shipped("spheric_test2.ron", 0.05));
    assert!(filtered.pipeline.contains("filter"));
    while filtered.state.exclusions.is_empty() && filtered.state.time < 6.0 {
        let next = filtered.state.time + 0.1;
        filtered.run_until(next).unwrap();
    }
    let first = filtered.state.exclusions.first().copied();
    assert!(first.is_some(), "with the filter no particle left by 6 s");

    let mut scene = shipped("spheric_test2.ron", 0.05);
    scene.physics.shepard_every = None;
    let mut plain = simulation(&scene);
    assert!(!plain.pipeline.contains("filter"));
    plain.run_until(6.0).unwrap();
    assert!(
        plain.state.exclusions.is_empty(),
        "without the filter {} left, the first {:?} (with it, the first {first:?})",
        plain.state.exclusions.len(),
        plain.state.exclusions.first()
    );
}
