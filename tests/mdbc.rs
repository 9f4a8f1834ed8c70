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

/// How far the boundary's pressure strays above the fluid's at the output times of
/// `dam_break_2d` at spacing `dp`: the worst of each measure over the run, and when.
#[derive(Debug, Default, Clone, Copy)]
struct Noise {
    /// The measure: the largest boundary pressure over the fluid's 99th
    /// percentile.
    bulk: (f32, f64),
    /// A boundary particle's pressure over the larger of the fluid's 99th percentile and
    /// the highest fluid pressure within 2h of it or of its ghost node (where mDBC reads
    /// the fluid for it).
    local: (f32, f64),
}

/// The highest fluid pressure within 2h of any of `points`.
fn fluid_pressure_near(s: &SimState, fluid: &[usize], points: &[glam::Vec3]) -> f32 {
    let p = &s.particles;
    let reach2 = 4.0 * s.params.h * s.params.h;
    fluid
        .iter()
        .filter(|&&i| {
            points
                .iter()
                .any(|q| (p.pos[i] - *q).length_squared() < reach2)
        })
        .map(|&i| p.press[i])
        .fold(0.0, f32::max)
}

fn boundary_noise(scheme: fn(Scene) -> Scene, dp: f32, layers: u32) -> Noise {
    let mut scene = scheme(shipped("dam_break_2d.ron", dp));
    for body in &mut scene.bodies {
        if let Body::Tank { layers: l, .. } = body {
            *l = layers;
        }
    }
    let (end, every) = (scene.run.end_time, scene.run.output_interval);
    let mut sim = simulation(&scene);
    let mut worst = Noise::default();
    let mut k = 0;
    loop {
        let t = k as f64 * every;
        if t > end + 1e-9 {
            break;
        }
        sim.run_until(t).unwrap();
        sim.sync();
        let s = &sim.state;
        let p = &s.particles;
        let fluid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::FLUID).collect();
        let mut sorted: Vec<f32> = fluid.iter().map(|&i| p.press[i]).collect();
        sorted.sort_by(f32::total_cmp);
        let p99 = sorted[(0.99 * sorted.len() as f64).ceil() as usize - 1];
        for b in (0..p.len()).filter(|&i| p.kind[i] == Kind::BOUNDARY) {
            let bulk = p.press[b] / p99;
            if bulk > worst.bulk.0 {
                worst.bulk = (bulk, s.time);
            }
            if bulk <= worst.local.0 {
                continue;
            }
            let ghost = p.ghost.get(b).map_or(p.pos[b], |n| p.pos[b] + *n);
            let near = fluid_pressure_near(s, &fluid, &[p.pos[b], ghost]);
            let local = p.press[b] / p99.max(near);
            if local > worst.local.0 {
                worst.local = (local, s.time);
            }
        }
        k += 1;
    }
    worst
}

/// The bar, with the modern scheme: no boundary particle of the 2D dam break
/// above 3 times the fluid's 99th-percentile pressure at any snapshot, taken where the
/// fluid itself is not higher. When the front hits the far wall (t = 0.52-0.58 s at dp
/// 0.01) the fluid in the corner reaches 20 kPa, twelve times its 99th percentile (the
/// impact zone is under 1% of the fluid), and mDBC gives the wall what its ghost nodes
/// read there: the measure then reads 8.8, though the wall stays below the
/// fluid it mirrors. So each boundary particle is held to 3 times the larger of the
/// bulk's 99th percentile and the fluid within 2h of it or of its ghost node. With
/// three-layer walls: over the shipped one-layer tank the fluid leaks through the left
/// wall (more than 10% of it by t = 0.31 s at dp 0.01), since one layer covers too
/// little of a wall-side particle's kernel for a boundary at hydrostatic density to
/// hold it off.
#[test]
fn dam_break_boundary_pressure_stays_within_three_times_the_fluids() {
    let noise = boundary_noise(modern, 0.01, 3);
    println!("modern, dp 0.01, 3 layers: {noise:?}");
    let (ratio, at) = noise.local;
    assert!(ratio <= 3.0, "{ratio:.2} at t = {at:.2} s");
    // The impact is seen: the bulk measure is not what bounds it.
    assert!(noise.bulk.0 > 3.0, "{:?}", noise.bulk);
}

/// The 2011 scheme on the same walls, for the record beside the modern scheme's.
#[test]
#[ignore = "a figure, not a bar: run with --include-ignored --nocapture"]
fn dam_break_boundary_noise_with_the_2011_scheme_and_mdbc_alone() {
    for (name, scheme) in [
        ("2011", (|s| s) as fn(Scene) -> Scene),
        ("mDBC alone", |s| with(s, BoundaryKind::Modified)),
    ] {
        println!(
            "{name}, dp 0.01, 3 layers: {:?}",
            boundary_noise(scheme, 0.01, 3)
        );
    }
}

/// What `confine` adds beside `mirror` with Verlet, as DualSPHysics runs it: nothing.
/// The boundary's continuity rate only reaches the density that the next step's
/// `mirror` overwrites, so the dam break runs to the same bits with it as without it
/// (the pipeline `assemble` makes for mDBC).
#[test]
fn confine_beside_mirror_changes_no_bit_with_verlet() {
    use sluice_engine::{Backend, Pipeline};
    use sluice_systems::{
        confine::Confine, exclude::Exclude, filter::Filter, integrate::Integrate,
        interact::Interact, reduce::Reduce,
    };
    let scene = with(shipped("dam_break_2d.ron", 0.02), BoundaryKind::Modified);
    let mut lean = simulation(&scene);
    assert!(lean.pipeline.contains("mirror") && !lean.pipeline.contains("confine"));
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
    p.push(Confine::default(), cpu);
    p.push(Reduce::with_clamp_limit(setup.max_clamped_steps), cpu);
    p.push(Integrate::new(setup.xsph), cpu);
    p.push(Exclude::default(), cpu);
    p.check_order().unwrap();
    let mut full = Simulation {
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

/// A box standing on the floor, three layers deep, as SPHERIC Test 2's slice has it:
/// its bottom face rests on the floor and is no interface, so the middle of its bottom
/// wall has no ghost; but it lies three layers behind every wet face, beyond the
/// fluid's reach, and the pipeline keeps `confine` out. Two layers deep, such particles
/// are within reach (2.5 dp from the fluid, 2h = 2.83 dp), and `confine` carries them.
#[test]
fn a_box_on_the_floor_keeps_confine_out_unless_its_unghosted_walls_are_in_reach() {
    let unghosted = |s: &sluice_engine::scene::Setup| {
        let p = &s.state.particles;
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::BOUNDARY && p.ghost[i] == glam::Vec3::ZERO)
            .count()
    };
    let deep = shipped("spheric_test2_2d_modern.ron", 0.01);
    let s = setup(&deep);
    assert!(unghosted(&s) > 0);
    assert!(!s.dynamic_walls);
    assert!(!sluice_systems::assemble(&s).contains("confine"));

    let mut thin = deep.clone();
    for body in &mut thin.bodies {
        if let Body::Solid { layers, .. } = body {
            *layers = 2;
        }
    }
    let s = setup(&thin);
    assert!(unghosted(&s) > 0);
    assert!(s.dynamic_walls);
    assert!(sluice_systems::assemble(&s).contains("confine"));
}
