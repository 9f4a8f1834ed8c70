//! Whole runs on every choice of backends: all on the CPU, all on the GPU, and mixed
//! pipelines, on a real adapter (Mesa's lavapipe in CI). They must stay within a stated
//! distance of each other: the same pairs, the same exclusions, positions and densities
//! apart only by the drift of rounding (WGSL's division and square root are not
//! correctly rounded, and it may fuse multiply-adds).

mod common;

use common::{parse, shipped, simulation};
use sluice_engine::gpu::{GpuColumns, GpuContext};
use sluice_engine::scene::Scene;
use sluice_engine::{Backend, Simulation};

/// The scene's simulation with the backends of `spec`; `None` (after a SKIPPED line)
/// when the pipeline needs a GPU and there is none, unless SLUICE_REQUIRE_GPU is set.
fn with_backends(scene: &Scene, spec: &str) -> Option<Simulation> {
    let mut sim = simulation(scene);
    sluice_systems::apply_backends(&mut sim.pipeline, spec).unwrap();
    if sim.pipeline.needs_gpu() {
        match GpuContext::new() {
            Ok(gpu) => sim.pipeline.set_gpu(GpuColumns::new(gpu)),
            Err(e) if std::env::var_os("SLUICE_REQUIRE_GPU").is_some() => {
                panic!("SLUICE_REQUIRE_GPU is set and {e}")
            }
            Err(e) => {
                println!("SKIPPED pipeline {spec}: {e}");
                return None;
            }
        }
    }
    Some(sim)
}

/// Runs `steps` steps with the backends of `spec` (`None` as for `with_backends`).
fn run_with(scene: &Scene, spec: &str, steps: usize) -> Option<Simulation> {
    let mut sim = with_backends(scene, spec)?;
    for _ in 0..steps {
        sim.step().unwrap_or_else(|e| panic!("{spec}: {e}"));
    }
    sim.sync();
    Some(sim)
}

/// Largest distance and density difference between the same particle (by id) in two
/// runs, which must hold the same particles.
fn largest_gap(a: &Simulation, b: &Simulation) -> (f32, f32) {
    let index = |s: &Simulation| {
        let mut v: Vec<(u32, usize)> = s.state.particles.id.iter().copied().zip(0..).collect();
        v.sort_unstable();
        v
    };
    let (ia, ib) = (index(a), index(b));
    assert_eq!(ia.len(), ib.len(), "different particle counts");
    let (pa, pb) = (&a.state.particles, &b.state.particles);
    let mut gap = (0f32, 0f32);
    for ((id_a, i), (id_b, j)) in ia.into_iter().zip(ib) {
        assert_eq!(id_a, id_b, "different particles");
        gap.0 = gap.0.max((pa.pos[i] - pb.pos[j]).length());
        gap.1 = gap.1.max((pa.rho[i] - pb.rho[j]).abs());
    }
    gap
}

/// The pipelines compared with the all-CPU run: all on the GPU, the neighbour list and
/// update on the GPU with the interaction on the CPU, and the reverse.
const SPECS: [&str; 3] = [
    "gpu",
    "gpu,interact=cpu,confine=cpu,filter=cpu",
    "cpu,interact=gpu,confine=gpu,filter=gpu",
];

fn compare(name: &str, scene: &Scene, steps: usize, pos_bound: f32, rho_bound: f32) {
    let cpu = run_with(scene, "cpu", steps).unwrap();
    for spec in SPECS {
        let Some(other) = run_with(scene, spec, steps) else {
            return;
        };
        let on_gpu = other
            .pipeline
            .stages()
            .iter()
            .filter(|s| s.backend == Backend::Gpu)
            .count();
        assert!(on_gpu > 0, "{spec}: nothing ran on the GPU");
        let (pos, rho) = largest_gap(&cpu, &other);
        println!(
            "{name}, {spec} ({on_gpu} systems on the GPU): largest position gap {pos:e} m, \
             density gap {rho:e} kg/m^3"
        );
        assert!(
            pos < pos_bound,
            "{name}, {spec}: a particle is {pos} m from its CPU twin"
        );
        assert!(
            rho < rho_bound,
            "{name}, {spec}: a density differs by {rho} kg/m^3"
        );
        assert_eq!(
            cpu.state.exclusions.len(),
            other.state.exclusions.len(),
            "{name}, {spec}: exclusions"
        );
        // Pairs within a hair of 2h can go either way once rounding has moved them.
        let (a, b) = (cpu.state.stats.pairs, other.state.stats.pairs);
        assert!(
            a.abs_diff(b) <= a / 10_000,
            "{name}, {spec}: pair counts {a} and {b}"
        );
        assert_eq!(cpu.state.step, other.state.step);
        let (g, h) = (&cpu.state.gauges, &other.state.gauges);
        assert_eq!(
            (&g.names, g.rows.len()),
            (&h.names, h.rows.len()),
            "{spec}: gauges"
        );
        assert!(
            g.names.is_empty() || g.rows.len() > 10,
            "{name}: too few samples"
        );
        for (row_cpu, row) in g.rows.iter().zip(&h.rows) {
            for ((name, a), b) in g.names.iter().zip(row_cpu).zip(row) {
                // Heights are found on a dp/4 scan and pressures are kernel sums.
                assert!(
                    (a - b).abs() <= 1e-3 * a.abs().max(1.0),
                    "{name}, {spec}: gauge reads {a} on the CPU and {b}"
                );
            }
        }
        let dt_gap = (cpu.state.time - other.state.time).abs();
        assert!(
            dt_gap < 1e-6 * cpu.state.time,
            "{name}, {spec}: clocks {} and {} s",
            cpu.state.time,
            other.state.time
        );
    }
}

/// The shipped 2D dam break, 300 steps into the collapse: rounding moves particles
/// apart by far less than dp.
#[test]
fn dam_break_2d_agrees_on_every_pipeline() {
    let scene = shipped("dam_break_2d.ron", 0.01);
    compare("dam_break_2d", &scene, 300, 1e-5, 0.01);
}

/// A 3D dam break against a box, with Shepard every 30 steps and XSPH.
#[test]
fn dam_break_3d_agrees_on_every_pipeline() {
    let scene = parse(
        "Scene(name: \"box3d\", dimension: 3,
        domain: (min: [-0.05, -0.05, -0.05], max: [0.85, 0.35, 0.6]), resolution: Dp(0.025),
        bodies: [Tank(min: [0.0, 0.0, 0.0], max: [0.8, 0.3, 0.5]),
        Solid(min: [0.5, 0.1, 0.0], max: [0.6, 0.2, 0.1]),
        Fluid(min: [0.0, 0.0, 0.0], max: [0.25, 0.3, 0.3])],
        gauges: (interval: 0.0005,
            heights: [(name: \"H\", from: Some(0.0), at: [0.1, 0.15])],
            pressures: [(name: \"P\", at: [0.0, 0.15, 0.05], normal: [1.0, 0.0, 0.0])]),
        run: (end_time: 1.0))",
    );
    compare("3D dam break", &scene, 200, 1e-5, 0.01);
}

/// A column on a floor with no side walls, in a domain that ends just past it: the
/// edge particles leave the domain within the first steps, so the GPU's exclusions are
/// counted, logged and dropped as the CPU's are.
#[test]
fn exclusions_agree_on_every_pipeline() {
    let scene = parse(
        "Scene(name: \"spill\", dimension: 2,
        domain: (min: [-0.012, -0.05], max: [0.412, 0.5]), resolution: Dp(0.02),
        bodies: [Solid(min: [-0.012, -0.04], max: [0.412, 0.0], layers: 2),
        Fluid(min: [0.0, 0.0], max: [0.4, 0.3])], run: (end_time: 1.0))",
    );
    let cpu = run_with(&scene, "cpu", 300).unwrap();
    assert!(
        cpu.state.exclusions.len() > 2,
        "the spill excluded only {} particles",
        cpu.state.exclusions.len()
    );
    compare("spill", &scene, 300, 1e-4, 0.05);
}

/// A NaN velocity stops an all-GPU run, as it stops a CPU one, with the same diagnosis:
/// the step, the particle and the field (the GPU's dt comes back NaN, and the columns
/// follow it for the CPU's search).
#[test]
fn a_nan_is_diagnosed_alike_on_every_pipeline() {
    let scene = shipped("dam_break_2d.ron", 0.01);
    let mut errors = Vec::new();
    for spec in ["cpu", "gpu", "gpu,interact=cpu"] {
        let Some(mut sim) = with_backends(&scene, spec) else {
            return;
        };
        let p = &mut sim.state.particles;
        let i = (0..p.len())
            .filter(|&i| p.kind[i] == sluice_engine::Kind::FLUID)
            .nth(100)
            .unwrap();
        let id = p.id[i];
        p.vel[i].y = f32::NAN;
        let err = sim.step().expect_err("a NaN velocity must stop the run");
        match &err {
            sluice_engine::StepError::NonFinite {
                step,
                id: got,
                field,
                ..
            } => assert_eq!(
                (*step, *got, *field),
                (0, id, sluice_engine::Field::Velocity),
                "{spec}: {err}"
            ),
            other => panic!("{spec}: expected a non-finite diagnosis, got {other}"),
        }
        errors.push(err.to_string());
    }
    assert!(errors.windows(2).all(|w| w[0] == w[1]), "{errors:#?}");
}
