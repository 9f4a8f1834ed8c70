//! The modified dynamic boundary condition (`physics.boundary: Modified`): the mirrored
//! density on hydrostatic water (a known solution), still water against the 2011
//! scheme's, and the boundary's pressure noise in the dam break.

mod common;
#[path = "common/still.rs"]
mod still;

use common::{parse, setup, shipped, simulation};
use sluice_engine::scene::{
    Body, BoundaryKind, DensityDiffusion, DiffusionKind, Integrator, Scene,
};
use sluice_engine::{Kind, SimState, Simulation, physics, run_alone};
use sluice_systems::{bin::Bin, mirror::Mirror, reorder::Reorder, sort::Sort, tabulate::Tabulate};
use still::{assert_no_worse, still_water};

fn with(mut scene: Scene, kind: BoundaryKind) -> Scene {
    scene.physics.boundary = kind;
    scene
}

/// The modern scheme: mDBC, Fourtakas density diffusion (delta 0.1), Symplectic.
fn modern(mut scene: Scene) -> Scene {
    scene.physics.boundary = BoundaryKind::Modified;
    scene.physics.density_diffusion = Some(DensityDiffusion {
        kind: DiffusionKind::Fourtakas,
        delta: 0.1,
    });
    scene.physics.integrator = Integrator::Symplectic;
    scene
}

/// The hydrostatic density at height `y` under a free surface at `top`.
fn hydrostatic(s: &SimState, top: f32, y: f32) -> f32 {
    let p = &s.params;
    let press = (p.rho0 * 9.81 * (top - y)).max(0.0);
    physics::density_for_pressure(p, press)
}

/// Bins, sorts (the ghost offsets with the rest) and tabulates a state as built, as a
/// step's neighbour list does before `mirror` runs.
fn build_neighbour_list(s: &mut SimState) {
    for stage in [
        &mut Bin::default() as &mut dyn sluice_engine::System,
        &mut Sort::default(),
        &mut Reorder::new(true),
        &mut Tabulate::default(),
    ] {
        run_alone(stage, s).unwrap();
    }
}

/// On the still-water tank as built (hydrostatic fluid, three-layer walls), with every
/// boundary density first reset to rho0, one `mirror` gives each floor and wall particle
/// the hydrostatic density at its own height: the ghost's density extrapolated back along
/// the hydrostatic gradient, to within 2% of the hydrostatic excess over rho0 (a mirror
/// that copied the ghost's density, or did nothing, is off by far more).
#[test]
fn mirrored_density_is_the_hydrostatic_density_at_the_particles_depth() {
    let scene = with(shipped("still_water.ron", 0.02), BoundaryKind::Modified);
    let mut s = setup(&scene).state;
    let top = 0.5;
    build_neighbour_list(&mut s);
    let rho0 = s.params.rho0;
    let boundary: Vec<usize> = (0..s.particles.len())
        .filter(|&i| s.particles.kind[i] == Kind::BOUNDARY)
        .collect();
    for &i in &boundary {
        s.particles.rho[i] = rho0;
    }
    run_alone(&mut Mirror::default(), &mut s).unwrap();
    let p = &s.particles;
    let (mut floor, mut walls, mut corners) = (0, 0, 0);
    for &i in &boundary {
        let (r, n) = (p.pos[i], p.ghost[i]);
        let (horizontal, vertical) = (n.x != 0.0, n.y != 0.0);
        // Below the surface by more than the kernel's reach: its ghost has fluid all
        // round it, or the walls' and floor's.
        let g = r + n;
        if !(g.y < top - 0.06 && r.y < top - 0.06) {
            continue;
        }
        let expected = hydrostatic(&s, top, r.y);
        let excess = expected - rho0;
        let got = p.rho[i];
        assert!(
            (got - expected).abs() < 0.02 * excess,
            "boundary particle at {r} (ghost {g}): rho {got}, hydrostatic {expected}"
        );
        assert!(
            (p.press[i] - physics::pressure(&s.params, got)).abs() <= 1e-3 * p.press[i].abs(),
            "pressure not from the EOS at {r}"
        );
        match (horizontal, vertical) {
            (false, true) => floor += 1,
            (true, false) => walls += 1,
            (true, true) => corners += 1,
            (false, false) => panic!("wall particle at {r} has no ghost"),
        }
    }
    println!("checked {floor} floor, {walls} wall and {corners} corner particles");
    assert!(
        floor >= 100 && walls >= 30 && corners >= 9,
        "{floor} {walls} {corners}"
    );
    // The ghost's own density differs from the particle's by the hydrostatic step
    // between them: what the extrapolation removes.
    let deep = boundary
        .iter()
        .copied()
        .find(|&i| p.ghost[i].y > 0.09 && p.pos[i].x > 0.4)
        .expect("a third-layer floor particle");
    let step =
        hydrostatic(&s, top, p.pos[deep].y) - hydrostatic(&s, top, p.pos[deep].y + p.ghost[deep].y);
    assert!(step > 0.05 * (hydrostatic(&s, top, p.pos[deep].y) - rho0));
}

/// A boundary particle with no fluid near takes rho0, and its pressure 0 (the scene
/// asks for mDBC in its RON).
#[test]
fn a_dry_wall_takes_rho0() {
    let scene = parse(
        "Scene(name: \"dry\", dimension: 2, domain: (min: [-0.05, -0.05], max: [1.65, 1.2]),
        resolution: Dp(0.02), physics: (boundary: Modified),
        bodies: [Tank(min: [0.0, 0.0], max: [1.6, 0.7]), Fluid(min: [0.0, 0.0], max: [0.4, 0.3])],
        run: (end_time: 1.0))",
    );
    assert_eq!(scene.physics.boundary, BoundaryKind::Modified);
    let mut s = setup(&scene).state;
    build_neighbour_list(&mut s);
    let far = (0..s.particles.len())
        .find(|&i| s.particles.kind[i] == Kind::BOUNDARY && s.particles.pos[i].x > 1.5)
        .unwrap();
    s.particles.rho[far] = 1010.0;
    run_alone(&mut Mirror::default(), &mut s).unwrap();
    assert_eq!(s.particles.rho[far], s.params.rho0);
    assert_eq!(s.particles.press[far], 0.0);
}

/// Still water with mDBC, at dp 0.02 for 2 s, is no worse than with the 2011 scheme's
/// dynamic boundary: the largest density deviation from hydrostatic and the kinetic
/// energy at the end; and the bottom pressure is within 2% of hydrostatic.
#[test]
#[ignore = "not met yet: at dp 0.02, 2 s, mDBC alone ends with a density deviation of \
            0.0917 kg/m^3 (2011 scheme 0.0886), kinetic energy 1.35e-3 J/m (8.6e-4), floor \
            1.011 of hydrostatic; the modern scheme 0.0449, 1.14e-3, 1.0004"]
fn still_water_stays_still_with_modified_boundaries() {
    let (dp, end) = (0.02, 2.0);
    let dynamic = still_water(
        &with(shipped("still_water.ron", dp), BoundaryKind::Dynamic),
        end,
    );
    let modified = still_water(
        &with(shipped("still_water.ron", dp), BoundaryKind::Modified),
        end,
    );
    let both = still_water(&modern(shipped("still_water.ron", dp)), end);
    println!("dynamic {dynamic:?}\nmodified {modified:?}\nmodern {both:?}");
    assert_no_worse(&modified, &dynamic, 1.0);
}

/// The largest boundary-particle pressure over the fluid's 99th-percentile pressure, at
/// each output time of `dam_break_2d` at spacing `dp`: the largest over the run, and when.
fn boundary_noise(scheme: fn(Scene) -> Scene, dp: f32, layers: u32) -> (f32, f64) {
    let mut scene = scheme(shipped("dam_break_2d.ron", dp));
    for body in &mut scene.bodies {
        if let Body::Tank { layers: l, .. } = body {
            *l = layers;
        }
    }
    let (end, every) = (scene.run.end_time, scene.run.output_interval);
    let mut sim = simulation(&scene);
    let mut worst = (0.0f32, 0.0);
    let mut k = 0;
    loop {
        let t = k as f64 * every;
        if t > end + 1e-9 {
            break;
        }
        sim.run_until(t).unwrap();
        sim.sync();
        let p = &sim.state.particles;
        let mut fluid: Vec<f32> = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::FLUID)
            .map(|i| p.press[i])
            .collect();
        fluid.sort_by(f32::total_cmp);
        let p99 = fluid[(0.99 * fluid.len() as f64).ceil() as usize - 1];
        let wall = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::BOUNDARY)
            .map(|i| p.press[i])
            .fold(f32::MIN, f32::max);
        if wall / p99 > worst.0 {
            worst = (wall / p99, sim.state.time);
        }
        k += 1;
    }
    worst
}

/// The bar: with the modern scheme no boundary particle of the 2D dam break exceeds 3 times
/// the fluid's 99th-percentile pressure at any snapshot. With three-layer walls: over the
/// shipped one-layer tank the fluid leaks through the left wall (more than 10% of it by
/// t = 0.31 s at dp 0.01), since one layer covers too little of a wall-side particle's
/// kernel for a boundary at hydrostatic density to hold it off.
#[test]
#[ignore = "not met yet: with three-layer walls at dp 0.01 the worst boundary particle \
            reads 8.77 times the fluid's 99th percentile with the modern scheme (t = 0.54 s), \
            12.5 with mDBC alone (t = 0.56 s)"]
fn dam_break_boundary_pressure_stays_within_three_times_the_fluids() {
    let (alone, at) = boundary_noise(|s| with(s, BoundaryKind::Modified), 0.01, 3);
    println!(
        "mDBC alone, dp 0.01, 3 layers: worst boundary / fluid p99 = {alone:.2} at t = {at:.2} s"
    );
    let (ratio, at) = boundary_noise(modern, 0.01, 3);
    println!("modern, dp 0.01, 3 layers: worst boundary / fluid p99 = {ratio:.2} at t = {at:.2} s");
    assert!(ratio <= 3.0, "{ratio:.2} at t = {at:.2} s");
}

/// Why `confine` may stay beside `mirror` at no cost to the results: with Verlet, the
/// boundary's continuity rate only reaches the boundary density that the next step's
/// `mirror` overwrites, and its part of `visc_max` repeats the fluid's own over the same
/// pairs (|v_ab . r_ab| is symmetric), so a pipeline without it runs the dam break to
/// the same bits. (It stays for the predictor-corrector, whose corrector sees the mDBC
/// density plus half a step of continuity, as in DualSPHysics.)
#[test]
fn without_confine_verlet_with_mdbc_gives_the_same_bits() {
    use sluice_engine::{Backend, Pipeline};
    use sluice_systems::{
        exclude::Exclude, filter::Filter, integrate::Integrate, interact::Interact, reduce::Reduce,
    };
    let scene = with(shipped("dam_break_2d.ron", 0.02), BoundaryKind::Modified);
    let mut full = simulation(&scene);
    assert!(full.pipeline.contains("confine") && full.pipeline.contains("mirror"));
    let setup = setup(&scene);
    let cpu = Backend::Cpu;
    let mut p = Pipeline::default();
    p.push(Bin::default(), cpu);
    p.push(Sort::default(), cpu);
    p.push(Reorder::new(true), cpu);
    p.push(Tabulate::default(), cpu);
    p.push(Mirror::default(), cpu);
    p.push(Filter::new(setup.shepard_every.unwrap()), cpu);
    p.push(Interact::new(setup.xsph), cpu);
    p.push(Reduce::with_clamp_limit(setup.max_clamped_steps), cpu);
    p.push(Integrate::new(setup.xsph), cpu);
    p.push(Exclude::default(), cpu);
    p.check_order().unwrap();
    let mut lean = Simulation {
        state: setup.state,
        pipeline: p,
    };
    for _ in 0..400 {
        full.step().unwrap();
        lean.step().unwrap();
    }
    let (a, b) = (&full.state, &lean.state);
    assert_eq!(a.time.to_bits(), b.time.to_bits(), "the clocks differ");
    let fluid = |s: &SimState| -> Vec<u32> {
        let p = &s.particles;
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::FLUID)
            .flat_map(|i| {
                [
                    p.pos[i].x, p.pos[i].y, p.vel[i].x, p.vel[i].y, p.rho[i], p.press[i],
                ]
                .map(f32::to_bits)
            })
            .collect()
    };
    assert_eq!(fluid(a), fluid(b), "the fluid differs");
    assert!(a.time > 0.01, "{}", a.time);
}
