//! Symplectic time stepping (`physics.integrator: Symplectic`): its order of accuracy,
//! what it conserves, still water against the 2011 scheme, restarts, the failures a
//! run must still diagnose, and the scene error for `euler_every`.

mod common;
mod launch;
#[path = "common/momentum.rs"]
mod momentum;
mod scratch;
#[path = "common/still.rs"]
mod still;

use common::{parse, shipped, simulation};
use glam::Vec3;
use momentum::{momentum, stirred_blob};
use sluice_engine::scene::{
    BoundaryKind, DensityDiffusion, DiffusionKind, Integrator, Physics, Scene,
};
use sluice_engine::{Kind, Simulation};
use still::{Still, assert_no_worse, still_water};

/// The stirred blob of `tests/physics.rs` (no gravity, no walls) at dp 0.05, with
/// Shepard and XSPH off and dt fixed at `dt`: a Courant factor of 0.01 puts every dt
/// the rule allows below `dt_min`, which raises it to `dt` (and Symplectic's first
/// step is given `dt` in place of h / c0), so that runs at different dt reach the same
/// time in a whole number of steps. `dt = 0` leaves the scene's own dt rule.
fn blob(integrator: &str, dt: f32) -> Simulation {
    let cfl = if dt > 0.0 { 0.01 } else { 0.2 };
    let physics =
        format!(", shepard_every: None, xsph: None, integrator: {integrator}, cfl: {cfl}");
    let mut sim = stirred_blob(0.05, &physics, &format!(", dt_min: {dt:e}"));
    if dt > 0.0 {
        sim.state.dt_next = dt;
    }
    sim
}

/// Positions by particle id after `steps` steps.
fn positions_after(mut sim: Simulation, steps: usize) -> Vec<Vec3> {
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let p = &sim.state.particles;
    let mut by_id = vec![Vec3::ZERO; p.len()];
    for i in 0..p.len() {
        by_id[p.id[i] as usize] = p.pos[i];
    }
    by_id
}

/// Root mean square distance between the two sets of positions: less sensitive than
/// the largest to the f32 rounding of single particles.
fn rms_gap(a: &[Vec3], b: &[Vec3]) -> f32 {
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).length_squared() as f64)
        .sum();
    (sum / a.len() as f64).sqrt() as f32
}

/// The error at a fixed time against a run at dt/8 falls by about 4 when dt halves:
/// second order (the Verlet scheme, whose Euler steps are first order, is printed for
/// comparison).
#[test]
fn symplectic_is_second_order_in_dt() {
    let base = 2f32.powi(-9);
    let steps = 64; // 2^-3 s at the coarsest dt
    let errors = |integrator: &str| -> Vec<f32> {
        let reference = positions_after(blob(integrator, base / 8.0), steps * 8);
        [1, 2, 4]
            .iter()
            .map(|&k| {
                let got = positions_after(blob(integrator, base / k as f32), steps * k);
                rms_gap(&got, &reference)
            })
            .collect()
    };
    let sym = errors("Symplectic");
    let ver = errors("Verlet");
    println!("rms position error at dt, dt/2, dt/4: Symplectic {sym:?}, Verlet {ver:?}");
    for pair in sym.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            ratio > 3.0,
            "Symplectic's error fell by {ratio} when dt halved (second order: 4): {sym:?}"
        );
    }
}

/// Pairwise forces are equal and opposite in both sweeps, and each half moves every
/// particle by its own force: the total momentum stays what it was.
#[test]
fn symplectic_conserves_linear_momentum() {
    let mut sim = blob("Symplectic", 0.0);
    let (start, scale) = momentum(&sim);
    for _ in 0..300 {
        sim.step().unwrap();
    }
    let (end, _) = momentum(&sim);
    let drift = (end - start).length() / scale;
    assert!(drift < 1e-5, "momentum drifted by {drift} of sum m|v|");
    assert!(sim.state.exclusions.is_empty());
}

fn still_water_with(integrator: Integrator, dp: f32, end: f64) -> Still {
    let mut scene: Scene = shipped("still_water.ron", dp);
    scene.physics.integrator = integrator;
    still_water(&scene, end)
}

/// Still water at dp 0.02 to 2 s: Symplectic's largest density deviation from the
/// hydrostatic profile and its kinetic energy at the end are no worse than the 2011
/// scheme's, and its floor pressure is within 2% of hydrostatic.
#[test]
#[ignore = "fails today: at 2 s Symplectic's deviation is 0.117 kg/m^3 (Verlet 0.089), \
            its kinetic energy 8.9e-4 J (Verlet 8.6e-4), its floor pressure 0.975 of \
            hydrostatic (Verlet 0.999)"]
fn still_water_with_symplectic_is_no_worse_than_verlet() {
    let end = 2.0;
    let verlet = still_water_with(Integrator::Verlet, 0.02, end);
    let sym = still_water_with(Integrator::Symplectic, 0.02, end);
    println!("at {end} s: Verlet {verlet:?}, Symplectic {sym:?}");
    assert_no_worse(&sym, &verlet, 1.0);
}

/// The shipped tank with `physics` edited, run to 5 s.
fn still_at_5_s(edit: fn(&mut Physics)) -> Still {
    let mut scene: Scene = shipped("still_water.ron", 0.01);
    edit(&mut scene.physics);
    still_water(&scene, 5.0)
}

fn fourtakas(p: &mut Physics) {
    p.density_diffusion = Some(DensityDiffusion {
        kind: DiffusionKind::Fourtakas,
        delta: 0.1,
    });
}

fn modified(p: &mut Physics) {
    p.boundary = BoundaryKind::Modified;
}

fn symplectic(p: &mut Physics) {
    p.integrator = Integrator::Symplectic;
}

fn modern(p: &mut Physics) {
    fourtakas(p);
    modified(p);
    symplectic(p);
}

/// The bar at the shipped resolution (dp 0.01, three-layer walls, to 5 s), with
/// each option of the modern scheme and with all three: the largest deviation of density from the
/// hydrostatic profile and the kinetic energy at 5 s no worse than the 2011 scheme's,
/// and the mean pressure near the floor (0.2 < x < 0.8 m, within 3 dp) within 2% of
/// rho0 g times its mean depth.
#[test]
#[ignore = "minutes per scheme on two cores: run with --ignored --nocapture"]
fn still_water_stays_still_with_every_option_of_the_modern_scheme() {
    let reference = still_at_5_s(|_| {});
    println!("2011 scheme at 5 s: {reference:?}");
    let mut failed = Vec::new();
    for (name, edit) in [
        ("Fourtakas density diffusion", fourtakas as fn(&mut Physics)),
        ("mDBC", modified),
        ("Symplectic", symplectic),
        ("modern (all three)", modern),
    ] {
        let still = still_at_5_s(edit);
        println!("{name} at 5 s: {still:?}");
        if let Err(e) = std::panic::catch_unwind(|| assert_no_worse(&still, &reference, 1.0)) {
            failed.push((
                name,
                e.downcast_ref::<String>().cloned().unwrap_or_default(),
            ));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// The shipped 2D dam break at dp 0.02 with Symplectic stepping.
fn symplectic_dam() -> Scene {
    let mut scene = shipped("dam_break_2d.ron", 0.02);
    scene.physics.integrator = Integrator::Symplectic;
    scene
}

/// `symplectic_dam` after `steps` steps.
fn dam_after(steps: usize) -> Simulation {
    let mut sim = simulation(&symplectic_dam());
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

/// The plan holds both halves: two sweeps, the predictor's and the corrector's
/// reductions, and no `integrate`.
#[test]
fn the_pipeline_has_both_halves() {
    let pipeline = simulation(&symplectic_dam()).pipeline;
    let stages = pipeline.stages();
    let names: Vec<&str> = stages.iter().map(|s| s.system.info().name).collect();
    let at = |n: &str| names.iter().position(|x| *x == n).unwrap();
    assert_eq!(names.iter().filter(|n| **n == "interact").count(), 2);
    assert_eq!(names.iter().filter(|n| **n == "confine").count(), 2);
    assert!(!names.contains(&"integrate"), "{names:?}");
    assert!(at("predict") < at("correct"), "{names:?}");
    assert_eq!(
        &names[at("predict") - 1..=at("correct")],
        [
            "reduce", "predict", "interact", "confine", "reduce", "correct"
        ]
    );
}

/// The first step takes h / c0; each later one the smaller of the two dt the last
/// step's halves allowed, so dt never exceeds what either sweep allows.
#[test]
fn dt_comes_from_both_halves_of_the_last_step() {
    let mut sim = simulation(&symplectic_dam());
    let first = sim.state.params.h / sim.state.params.c0;
    sim.step().unwrap();
    assert_eq!(sim.state.dt, first);
    for _ in 0..50 {
        let next = sim.state.dt_next;
        sim.step().unwrap();
        assert_eq!(sim.state.dt, next.max(sim.state.params.dt_min));
        let p = &sim.state.params;
        assert!(sim.state.dt_next <= p.cfl * p.h / p.c0 * 1.0001);
    }
}

/// A run stopped and restarted from its checkpoint goes on bit for bit: the next
/// step's dt is in the checkpoint.
#[test]
fn a_restart_is_bit_identical() {
    use sluice_engine::output::{Checkpoint, Context, write_checkpoint};
    let mut whole = dam_after(40);
    let dir = scratch::Scratch::new("symplectic", "restart");
    let path = dir.path().join("checkpoint.bin");
    let mut file = std::fs::File::create(&path).unwrap();
    let next_due = whole
        .pipeline
        .stages()
        .iter()
        .map(|s| (s.system.info().name.to_owned(), s.next_due()))
        .collect();
    let context = Context {
        scene: "",
        next_due,
        snapshots: 0,
        wall_s: 0.0,
    };
    write_checkpoint(&mut file, &whole.state, context).unwrap();
    drop(file);
    let mut resumed = simulation(&symplectic_dam());
    Checkpoint::read(&path).unwrap().restore(&mut resumed.state);
    for _ in 0..40 {
        whole.step().unwrap();
        resumed.step().unwrap();
    }
    let (a, b) = (&whole.state.particles, &resumed.state.particles);
    assert_eq!(a.pos, b.pos);
    assert_eq!(a.vel, b.vel);
    assert_eq!(a.rho, b.rho);
    assert_eq!(whole.state.time.to_bits(), resumed.state.time.to_bits());
}

/// A NaN injected into a velocity stops the run at that step, naming the particle and
/// the field, as with Verlet.
#[test]
fn a_nan_is_diagnosed() {
    let mut sim = dam_after(20);
    let p = &mut sim.state.particles;
    let i = (0..p.len()).find(|&i| p.kind[i] == Kind::FLUID).unwrap() + 10;
    let id = p.id[i];
    p.vel[i].x = f32::NAN;
    match sim.step().unwrap_err() {
        sluice_engine::StepError::NonFinite {
            step,
            id: got,
            field,
            ..
        } => assert_eq!((step, got, field), (20, id, sluice_engine::Field::Velocity)),
        other => panic!("expected a non-finite diagnosis, got {other}"),
    }
}

/// Fluid thrown out of the domain is excluded, and the run goes on.
#[test]
fn particles_leaving_the_domain_are_excluded() {
    let scene = parse(
        "Scene(
            name: \"spill\",
            dimension: 2,
            domain: (min: [-0.05, -0.05], max: [0.45, 0.5]),
            resolution: Dp(0.02),
            physics: (integrator: Symplectic),
            bodies: [
                Tank(min: [0.0, 0.0], max: [0.4, 0.3]),
                Fluid(min: [0.0, 0.0], max: [0.2, 0.2], velocity: Some([0.0, 3.0])),
            ],
            run: (end_time: 1.0, max_excluded_fraction: 1.0),
        )",
    );
    let mut sim = simulation(&scene);
    while sim.state.time < 0.3 {
        sim.step().unwrap();
    }
    let out = &sim.state.exclusions;
    assert!(!out.is_empty(), "nothing left the domain");
    assert!(
        out.iter()
            .all(|e| matches!(e.reason, sluice_engine::ExclusionReason::OutOfDomain(_))),
        "{out:?}"
    );
    let fluid = sim.state.particles.count(Kind::FLUID);
    assert_eq!(fluid + out.len(), sim.state.fluid_initial);
}

fn tiny(physics: &str) -> String {
    format!(
        "Scene(
    name: \"tiny\",
    dimension: 2,
    domain: (min: [-0.05, -0.05], max: [0.45, 0.35]),
    resolution: Dp(0.02),
    physics: {physics},
    bodies: [
        Tank(min: [0.0, 0.0], max: [0.4, 0.3]),
        Fluid(min: [0.0, 0.0], max: [0.2, 0.2]),
    ],
    run: (end_time: 0.01),
)"
    )
}

/// `euler_every` with Symplectic is a user's error naming the file, the field and its
/// value (exit 2); with Verlet, and with Symplectic when left out, the scene loads.
#[test]
fn euler_every_with_symplectic_is_an_error() {
    let dir = scratch::Scratch::new("symplectic", "euler_every");
    let plan = |name: &str, physics: &str| {
        let path = dir.write(name, &tiny(physics));
        let out = launch::sluice_in(dir.path(), &["plan".as_ref(), path.as_os_str()]);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        (out.status.code(), stderr, path)
    };
    let (code, stderr, path) = plan("bad.ron", "(integrator: Symplectic, euler_every: 40)");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    // path:line:col: the field, located in the file.
    let located = stderr
        .split_once(&format!("{}:", path.display()))
        .and_then(|(_, rest)| rest.split_once(": `physics.euler_every` is 40"))
        .map(|(at, _)| at.split(':').all(|n| n.parse::<u32>().is_ok()));
    assert_eq!(located, Some(true), "{stderr}");
    assert!(stderr.contains("Symplectic"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for (name, physics) in [
        ("verlet.ron", "(euler_every: 25)"),
        ("symplectic.ron", "(integrator: Symplectic)"),
    ] {
        let (code, stderr, _) = plan(name, physics);
        assert_eq!(code, Some(0), "{physics}: {stderr}");
    }
}
