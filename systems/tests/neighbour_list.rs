//! The neighbour list (bin, sort, reorder, tabulate) against brute force.

use std::collections::BTreeSet;
use std::path::Path;

use glam::Vec3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sluice_engine::{Kind, SimState, scene};
use sluice_systems::neighbours::{hits, rows};
use sluice_systems::{bin::Bin, reorder::Reorder, sort::Sort, tabulate::Tabulate};

/// A state with the scene's parameters and grid; its particles are then replaced.
fn state(dim: u32) -> SimState {
    let v = |x: f32| {
        if dim == 3 {
            format!("[{x}, {x}, {x}]")
        } else {
            format!("[{x}, {x}]")
        }
    };
    let text = format!(
        "Scene(name: \"t\", dimension: {dim}, domain: (min: {}, max: {}), \
         resolution: Dp(0.05), bodies: [Fluid(min: {}, max: {})], run: (end_time: 1.0))",
        v(0.0),
        v(1.0),
        v(0.2),
        v(0.6)
    );
    let path = Path::new("neighbour_list.ron");
    let scene = scene::parse(path, &text).expect("valid scene");
    scene::build(&scene, path).expect("buildable scene").state
}

/// Random particles, a share of them exactly on cell faces and on the domain's faces.
fn scatter(s: &mut SimState, n: usize, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let dim = s.params.dim as usize;
    let (min, max) = (
        Vec3::from_slice(&s.params.domain_min[..3]),
        Vec3::from_slice(&s.params.domain_max[..3]),
    );
    let cell = s.grid.cell;
    let p = &mut s.particles;
    p.pos.clear();
    p.kind.clear();
    for _ in 0..n {
        let mut x = [0.0f32; 3];
        for (a, xa) in x.iter_mut().enumerate().take(dim) {
            *xa = match rng.random_range(0..10) {
                0 => min[a],
                1 => max[a],
                2 | 3 => min[a] + cell * rng.random_range(0..=(s.grid.dims[a])) as f32,
                _ => rng.random_range(min[a]..max[a]),
            }
            .min(max[a]);
        }
        p.pos.push(Vec3::from_array(x));
        p.kind.push(if rng.random_bool(0.3) {
            Kind::BOUNDARY
        } else {
            Kind::FLUID
        });
    }
    let n = p.pos.len();
    p.vel = vec![Vec3::ZERO; n];
    p.vel_prev = vec![Vec3::ZERO; n];
    p.rho = (0..n).map(|i| 1000.0 + i as f32).collect();
    p.rho_prev = p.rho.clone();
    p.press = vec![0.0; n];
    p.id = (0..n as u32).collect();
    p.size_transients(false, false);
}

fn build_list(s: &mut SimState) {
    sluice_engine::run_alone(&mut Bin::default(), s).unwrap();
    sluice_engine::run_alone(&mut Sort::default(), s).unwrap();
    sluice_engine::run_alone(&mut Reorder::default(), s).unwrap();
    sluice_engine::run_alone(&mut Tabulate::default(), s).unwrap();
}

#[test]
fn neighbour_search_finds_exactly_the_brute_force_pairs() {
    for (dim, n, seed) in [(2, 3000, 1), (3, 4000, 2), (3, 500, 3)] {
        let mut s = state(dim);
        scatter(&mut s, n, seed);
        build_list(&mut s);
        let p = &s.particles;
        let r2max = 4.0 * s.params.h * s.params.h;
        let mut total = 0;
        for a in 0..p.len() {
            let mut found = BTreeSet::new();
            let cell = s.grid.unlinear(p.key[a] % s.grid.ncells());
            for offset in [0, s.grid.ncells()] {
                for (start, end) in rows(&s.grid, &s.cell_begin, cell, offset) {
                    for (b, _, _) in hits(&p.pos, start, end, p.pos[a], r2max) {
                        assert!(found.insert(p.id[b]), "{dim}D: pair ({a}, {b}) seen twice");
                    }
                }
            }
            let brute: BTreeSet<u32> = (0..p.len())
                .filter(|&b| (p.pos[a] - p.pos[b]).length_squared() < r2max)
                .map(|b| p.id[b])
                .collect();
            assert_eq!(found, brute, "{dim}D: neighbours of particle {}", p.id[a]);
            total += found.len();
        }
        assert!(
            total > 5 * n,
            "{dim}D: only {total} pairs: the test is too sparse"
        );
    }
}

#[test]
fn sort_and_reorder_permute_without_loss_or_duplication() {
    let mut s = state(3);
    scatter(&mut s, 5000, 7);
    let before = s.particles.clone();
    build_list(&mut s);
    let p = &s.particles;
    assert_eq!(p.len(), before.len());
    let ids: BTreeSet<u32> = p.id.iter().copied().collect();
    assert_eq!(ids.len(), p.len(), "an id is duplicated");
    assert_eq!(ids, before.id.iter().copied().collect());
    // Every column moved with its particle (ids were the old indices).
    for i in 0..p.len() {
        let old = p.id[i] as usize;
        assert_eq!(p.pos[i], before.pos[old]);
        assert_eq!(p.rho[i], before.rho[old]);
        assert_eq!(p.kind[i], before.kind[old]);
    }
    // Sorted by key, boundary before fluid, and stable among equal keys.
    for w in 0..p.len() - 1 {
        assert!(p.key[w] <= p.key[w + 1]);
        if p.key[w] == p.key[w + 1] {
            assert!(
                p.id[w] < p.id[w + 1],
                "unstable order within key {}",
                p.key[w]
            );
        }
    }
    let nb = s.boundary_range().end;
    assert!(p.kind[..nb].iter().all(|&k| k == Kind::BOUNDARY));
    assert!(p.kind[nb..].iter().all(|&k| k == Kind::FLUID));
    // cell_begin brackets exactly the particles of each key.
    for k in 0..s.grid.nkeys() as usize {
        let (b, e) = (s.cell_begin[k] as usize, s.cell_begin[k + 1] as usize);
        assert!(p.key[b..e].iter().all(|&x| x as usize == k));
    }
}

#[test]
fn excluded_particles_are_dropped_by_the_next_reorder() {
    let mut s = state(2);
    scatter(&mut s, 1000, 11);
    let gone: Vec<u32> = (0..1000).step_by(7).collect();
    for &i in &gone {
        s.particles.kind[i as usize] = Kind::EXCLUDED;
    }
    build_list(&mut s);
    let p = &s.particles;
    assert_eq!(p.len(), 1000 - gone.len());
    assert!(p.id.iter().all(|id| !gone.contains(id)));
    assert_eq!(s.fluid_range().end, p.len());
}
