//! The force gauge: the force the fluid exerts on a body, checked against Newton's third
//! law on a moving state and against hydrostatics in a still tank.

mod common;

use glam::{DVec3, Vec3};
use sluice_engine::scene::{SceneBody, Shape};
use sluice_engine::{GaugeLog, Kind, SimState, run_alone};
use sluice_systems::bin::Bin;
use sluice_systems::interact::Interact;
use sluice_systems::probe::Probe;
use sluice_systems::reorder::Reorder;
use sluice_systems::sort::Sort;
use sluice_systems::tabulate::Tabulate;

use common::{parse, setup, simulation};

/// A 2D tank (body 0) with a box on its floor (body 1), both gauged, and `fluid`.
fn tank_with_box(dp: f32, fluid: &str, end: f64) -> String {
    format!(
        "Scene(name: \"box\", dimension: 2, domain: (min: [-0.1, -0.1], max: [1.1, 0.8]),
        resolution: Dp({dp}),
        bodies: [Tank(min: [0.0, 0.0], max: [1.0, 0.7], layers: 3),
            Solid(min: [0.4, 0.0], max: [0.6, 0.1], layers: 3), {fluid}],
        gauges: (interval: 0.01, forces: [(name: \"tank\", body: 0), (name: \"box\", body: 1)]),
        run: (end_time: {end}))"
    )
}

/// A gauge's column of the log.
fn column(log: &GaugeLog, name: &str) -> Vec<f64> {
    let s = log
        .series(name)
        .unwrap_or_else(|| panic!("no column {name}"));
    s.into_iter().map(f64::from).collect()
}

/// The state's neighbour list rebuilt, as a step leaves it before the interaction.
fn rebuilt(mut s: SimState) -> SimState {
    run_alone(&mut Bin::default(), &mut s).unwrap();
    run_alone(&mut Sort::default(), &mut s).unwrap();
    run_alone(&mut Reorder::new(false), &mut s).unwrap();
    run_alone(&mut Tabulate::default(), &mut s).unwrap();
    s
}

/// On a dam break in mid-flow, with every wall in some gauge, the forces on the walls are
/// what the walls take from the fluid's momentum: `m sum_fluid (a - g)` from `interact`
/// on the same state is minus their sum. The pair terms are the same operations on both
/// sides, so only the order of the sums differs (and the fluid's internal forces, which
/// cancel pair by pair, leave their rounding): a wrong sign, a missing viscosity or a
/// pressure term of the wrong particle is off by far more than the 1e-3 allowed.
#[test]
fn the_walls_take_what_the_fluid_loses() {
    let text = tank_with_box(0.02, "Fluid(min: [0.0, 0.0], max: [0.3, 0.4])", 1.0);
    let mut sim = simulation(&parse(&text));
    sim.run_until(0.35).unwrap();
    sim.sync();
    let mut s = rebuilt(sim.state);
    let speed = s
        .particles
        .vel
        .iter()
        .map(|v| v.length())
        .fold(0.0, f32::max);
    assert!(speed > 1.0, "the fluid is moving ({speed} m/s)");
    let mut probe = Probe::from_setup(&setup(&parse(&text)));
    let mut s_probe = s.clone();
    run_alone(&mut Interact::new(false), &mut s).unwrap();
    run_alone(&mut probe, &mut s_probe).unwrap();
    let row = s_probe.gauges.rows.last().unwrap();
    let names = &s_probe.gauges.names;
    assert_eq!(names, &["tank_Fx", "tank_Fy", "box_Fx", "box_Fy"]);
    let walls = DVec3::new(
        f64::from(row[0]) + f64::from(row[2]),
        f64::from(row[1]) + f64::from(row[3]),
        0.0,
    );
    let p = &s.particles;
    let (m, g) = (
        s.params.mass as f64,
        Vec3::from_slice(&s.params.gravity[..3]),
    );
    let lost: DVec3 = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::FLUID)
        .map(|i| (p.acc[i] - g).as_dvec3() * m)
        .sum();
    let gap = (walls + lost).length();
    assert!(
        gap <= 1e-3 * walls.length(),
        "walls {walls} against the fluid's {lost}: gap {gap}"
    );
    // The box is in the flow's way: the fluid pushes it downstream.
    assert!(row[2] > 0.0, "the box is pushed along +x ({})", row[2]);
}

/// Still water 0.5 m deep over a 0.2 m wide, 0.1 m tall box on the floor: averaged over
/// the last half second, the walls together carry the water's weight (within 1%), the
/// box the column above its top (within 5%: the corners' fluid pushes on it at a slant),
/// and no net sideways force (within 1% of its weight). A wall of dynamic boundary
/// particles meets the fluid half a spacing beyond its outer layer (the interface mDBC
/// mirrors across), so the box the fluid sees is dp wider and dp/2 taller.
#[test]
fn still_water_rests_its_weight_on_the_walls() {
    let text = tank_with_box(0.02, "Fluid(min: [0.0, 0.0], max: [1.0, 0.5])", 1.5);
    let mut sim = simulation(&parse(&text));
    sim.run_until(1.5).unwrap();
    sim.sync();
    let s = &sim.state;
    let log = &s.gauges;
    let late: Vec<usize> = (0..log.times.len())
        .filter(|&i| log.times[i] >= 1.0)
        .collect();
    let mean = |name: &str| {
        let c = column(log, name);
        late.iter().map(|&i| c[i]).sum::<f64>() / late.len() as f64
    };
    let p = &s.particles;
    let fluid = (0..p.len()).filter(|&i| p.kind[i] == Kind::FLUID).count();
    assert_eq!(fluid, s.fluid_initial, "no fluid lost");
    let g = 9.81;
    let weight = fluid as f64 * s.params.mass as f64 * g;
    let down = mean("tank_Fy") + mean("box_Fy");
    assert!(
        (down + weight).abs() <= 0.01 * weight,
        "walls carry {down} N/m of a weight of {weight} N/m"
    );
    let (rho0, dp) = (s.params.rho0 as f64, s.params.dp as f64);
    let surface = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::FLUID)
        .map(|i| p.pos[i].y as f64)
        .fold(f64::MIN, f64::max)
        + 0.5 * dp;
    let column_weight = rho0 * g * (surface - (0.1 + 0.5 * dp)) * (0.2 + dp);
    let on_box = mean("box_Fy");
    assert!(
        (on_box + column_weight).abs() <= 0.05 * column_weight,
        "the box carries {on_box} N/m, the column above it weighs {column_weight} N/m"
    );
    let sideways = mean("box_Fx");
    assert!(
        sideways.abs() <= 0.01 * column_weight,
        "the box is pushed sideways by {sideways} N/m"
    );
}

/// The shipped SPHERIC Test 2 scenes gauge the force on their box: the probe's force
/// gauge holds exactly the ids of the Solid's particles, every one a boundary particle.
#[test]
fn the_shipped_test_case_gauges_the_box() {
    for name in ["spheric_test2.ron", "spheric_test2_modern.ron"] {
        let setup = setup(&common::shipped(name, 0.05));
        let probe = Probe::from_setup(&setup);
        let [gauge] = &probe.forces[..] else {
            panic!("{name}: one force gauge, not {:?}", probe.forces)
        };
        assert_eq!(gauge.name, "box", "{name}");
        let mut bodies = setup.world.query::<&SceneBody>();
        let solid = bodies
            .iter()
            .find(|b| b.shape == Shape::Solid)
            .expect("a Solid body");
        assert_eq!(gauge.ids, solid.ids, "{name}");
        let p = &setup.state.particles;
        let on_box: Vec<usize> = (0..p.len())
            .filter(|&i| gauge.ids.contains(&p.id[i]))
            .collect();
        assert!(on_box.len() > 50, "{name}: {} box particles", on_box.len());
        assert!(
            on_box.iter().all(|&i| p.kind[i] == Kind::BOUNDARY),
            "{name}"
        );
    }
}
