//! CPU/GPU parity of the systems that have a GPU twin, on a real adapter (Mesa's
//! lavapipe in CI). Without an adapter the tests print a SKIPPED line, unless
//! SLUICE_REQUIRE_GPU is set, which makes "no adapter" a failure.

use glam::Vec3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sluice_engine::gpu::GpuContext;
use sluice_engine::{Grid, Kind};
use sluice_systems::bin::{BinGpu, bin};

fn gpu(test: &str) -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(g) => Some(g),
        Err(e) if std::env::var_os("SLUICE_REQUIRE_GPU").is_some() => {
            panic!("{test}: SLUICE_REQUIRE_GPU is set and {e}")
        }
        Err(e) => {
            println!("SKIPPED {test}: {e}");
            None
        }
    }
}

#[test]
fn bin_gives_the_same_keys_on_cpu_and_gpu() {
    let Some(gpu) = gpu("bin_gives_the_same_keys_on_cpu_and_gpu") else {
        return;
    };
    for dim in [2u32, 3] {
        let (min, max) = (Vec3::new(-0.1, -0.2, -0.3), Vec3::new(1.1, 0.9, 0.7));
        let grid = Grid::new(min, max, 0.07, dim);
        let mut rng = StdRng::seed_from_u64(dim as u64);
        let n = 20_000;
        let mut pos = Vec::with_capacity(n);
        let mut kind = Vec::with_capacity(n);
        for i in 0..n {
            // A third of the particles exactly on cell faces or on the domain's faces.
            let mut p = Vec3::ZERO;
            for a in 0..dim as usize {
                p[a] = match rng.random_range(0..6) {
                    0 => min[a],
                    1 => max[a],
                    2 => min[a] + grid.cell * rng.random_range(0..=grid.dims[a]) as f32,
                    _ => rng.random_range(min[a]..max[a]),
                };
            }
            pos.push(p);
            kind.push(match i % 7 {
                0 => Kind::EXCLUDED,
                1 | 2 => Kind::BOUNDARY,
                _ => Kind::FLUID,
            });
        }
        let mut cpu = vec![0; n];
        bin(&grid, &pos, &kind, &mut cpu);
        let gpu_keys = BinGpu::new(&gpu).keys(&gpu, &grid, &pos, &kind);
        let differ = (0..n).filter(|&i| cpu[i] != gpu_keys[i]).count();
        assert_eq!(
            differ, 0,
            "{dim}D: {differ} of {n} keys differ ({})",
            gpu.info.name
        );
    }
}

/// A scene's state after `steps` CPU steps, with its neighbour list rebuilt.
fn moving_state(text: &str, steps: usize) -> sluice_engine::SimState {
    use sluice_engine::{Simulation, System, scene};
    let path = std::path::Path::new("parity.ron");
    let setup = scene::build(&scene::parse(path, text).unwrap(), path).unwrap();
    let pipeline = sluice_systems::assemble(&setup);
    let mut sim = Simulation {
        state: setup.state,
        pipeline,
    };
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let mut s = sim.state;
    sluice_systems::bin::Bin::default().run_cpu(&mut s).unwrap();
    sluice_systems::sort::Sort::default()
        .run_cpu(&mut s)
        .unwrap();
    sluice_systems::reorder::Reorder::default()
        .run_cpu(&mut s)
        .unwrap();
    sluice_systems::tabulate::Tabulate.run_cpu(&mut s).unwrap();
    s
}

/// The largest difference between two columns, relative to the largest magnitude.
fn relative_gap(a: &[f32], b: &[f32]) -> f32 {
    let scale = a.iter().fold(0f32, |m, x| m.max(x.abs())).max(1e-30);
    a.iter().zip(b).fold(0f32, |m, (x, y)| m.max((x - y).abs())) / scale
}

fn flat(v: &[Vec3]) -> Vec<f32> {
    v.iter().flat_map(|x| x.to_array()).collect()
}

#[test]
fn interact_agrees_on_cpu_and_gpu() {
    let Some(gpu) = gpu("interact_agrees_on_cpu_and_gpu") else {
        return;
    };
    let dam_2d =
        "Scene(name: \"p2\", dimension: 2, domain: (min: [-0.05, -0.05], max: [1.65, 1.2]),
        resolution: Dp(0.01), bodies: [Tank(min: [0.0, 0.0], max: [1.6, 0.7]),
        Fluid(min: [0.0, 0.0], max: [0.4, 0.3])], run: (end_time: 1.0))";
    let dam_3d = "Scene(name: \"p3\", dimension: 3,
        domain: (min: [-0.05, -0.05, -0.05], max: [0.85, 0.35, 0.6]), resolution: Dp(0.025),
        bodies: [Tank(min: [0.0, 0.0, 0.0], max: [0.8, 0.3, 0.5]),
        Solid(min: [0.5, 0.1, 0.0], max: [0.6, 0.2, 0.1]),
        Fluid(min: [0.0, 0.0, 0.0], max: [0.25, 0.3, 0.3])], run: (end_time: 1.0))";
    for (name, text) in [("2D dam break", dam_2d), ("3D dam break", dam_3d)] {
        let s = moving_state(text, 300);
        let fluid = s.fluid_range();
        let p = &s.particles;
        let cols = sluice_systems::neighbours::Columns {
            pos: &p.pos,
            vel: &p.vel,
            rho: &p.rho,
            press: &p.press,
            key: &p.key,
        };
        let n = fluid.len();
        let (mut acc, mut drho, mut visc, mut vel_move) = (
            vec![Vec3::ZERO; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![Vec3::ZERO; n],
        );
        let rates = sluice_systems::interact::Rates {
            acc: &mut acc,
            drho: &mut drho,
            visc_max: &mut visc,
            vel_move: &mut vel_move,
        };
        let mut scratch = Vec::new();
        let pairs = sluice_systems::interact::interact(
            &s.params,
            &s.grid,
            &s.cell_begin,
            &cols,
            fluid.start,
            rates,
            &mut scratch,
        );
        let g = sluice_systems::interact::InteractGpu::new(&gpu).rates(&gpu, &s, true);
        // The same pairs in the same order: only rounding differs (WGSL's division and
        // square root are not correctly rounded, and it may fuse multiply-adds).
        assert!(
            pairs > 100 * n as u64 / 10,
            "{name}: too few pairs ({pairs})"
        );
        assert!(
            pairs.abs_diff(g.pairs) <= pairs / 100_000,
            "{name}: pairs {pairs} vs {}",
            g.pairs
        );
        let bound = 1e-4;
        for (what, cpu, gpu) in [
            // The GPU returns whole columns; the fluid's entries are the computed ones.
            ("acc", flat(&acc), flat(&g.acc[fluid.clone()])),
            ("drho", drho.clone(), g.drho[fluid.clone()].to_vec()),
            ("visc_max", visc.clone(), g.visc_max[fluid.clone()].to_vec()),
            (
                "vel_move",
                flat(&vel_move),
                flat(&g.vel_move[fluid.clone()]),
            ),
        ] {
            let gap = relative_gap(&cpu, &gpu);
            assert!(
                gap < bound,
                "{name}: {what} differs by {gap:e} of its largest value"
            );
        }
    }
}
