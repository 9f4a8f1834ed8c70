use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sluice_engine::gpu::{GpuColumns, GpuContext};
use sluice_engine::{SimState, Simulation, scene};
use sluice_systems::bin::Bin;
use sluice_systems::sort::{SortGpu, sort};

use crate::common::{DAM_2D, DAM_3D, gpu, moving_state};

/// `n` keys below `nkeys` drawn from about n / 20 distinct values (so most keys repeat
/// and stability decides the order), always including 0 and nkeys - 1.
fn repeating_keys(rng: &mut StdRng, n: usize, nkeys: u32) -> Vec<u32> {
    let values: Vec<u32> = (0..(n / 20).max(1))
        .map(|_| rng.random_range(0..nkeys))
        .chain([0, nkeys - 1])
        .collect();
    (0..n)
        .map(|_| values[rng.random_range(0..values.len())])
        .collect()
}

fn cpu_order(keys: &[u32], nkeys: u32) -> Vec<u32> {
    let mut order = Vec::new();
    sort(keys, nkeys, &mut Vec::new(), &mut order);
    order
}

/// Asserts the GPU's permutation is the CPU's, entry for entry.
fn assert_same_order(gpu: &GpuContext, sorter: &mut SortGpu, case: &str, keys: &[u32], nkeys: u32) {
    let cpu = cpu_order(keys, nkeys);
    let gpu_order = sorter.order(gpu, keys, nkeys);
    assert_eq!(gpu_order.len(), keys.len(), "{case}: length");
    let differ = (0..keys.len()).filter(|&i| cpu[i] != gpu_order[i]).count();
    assert_eq!(
        differ,
        0,
        "{case}: {differ} of {} entries differ, first at {:?}",
        keys.len(),
        (0..keys.len()).find(|&i| cpu[i] != gpu_order[i])
    );
}

/// Random keys with many duplicates, from no keys to 1.1M and from one digit pass
/// (nkeys <= 256) to four (nkeys > 2^24): the radix sort's permutation is the stable
/// counting sort's exactly. The sizes straddle a tile (256 keys); past 1M keys the
/// histogram's block sums take more than one chunk of the single-workgroup scan. The
/// key counts straddle the digit boundaries, and one key value only is the degenerate
/// case where every pass leaves the order alone.
#[test]
fn sort_gives_the_cpu_permutation_on_random_keys() {
    let Some(gpu) = gpu("sort_gives_the_cpu_permutation_on_random_keys") else {
        return;
    };
    let mut sorter = SortGpu::new(&gpu);
    let mut rng = StdRng::seed_from_u64(7);
    let cases: &[(usize, &[u32])] = &[
        (0, &[1, 300]),
        (1, &[1, 70_000]),
        (2, &[2]),
        (255, &[256]),
        (256, &[257]),
        (257, &[1 << 16]),
        (4_099, &[(1 << 16) + 1, 1]),
        (65_537, &[300, 1 << 20]),
        (300_000, &[5_000, 70_001, (1 << 24) + 1]),
        (1_100_000, &[70_001]),
    ];
    for &(n, nkeys) in cases {
        for &nkeys in nkeys {
            let keys = repeating_keys(&mut rng, n, nkeys);
            assert_same_order(
                &gpu,
                &mut sorter,
                &format!("n {n}, nkeys {nkeys}"),
                &keys,
                nkeys,
            );
        }
    }
}

/// Already sorted and reverse-sorted keys (with runs of equal keys): the identity and
/// the reversal of runs, where an unstable scatter would show at once.
#[test]
fn sort_gives_the_cpu_permutation_on_sorted_and_reversed_keys() {
    let Some(gpu) = gpu("sort_gives_the_cpu_permutation_on_sorted_and_reversed_keys") else {
        return;
    };
    let mut sorter = SortGpu::new(&gpu);
    for (n, nkeys) in [(1_000usize, 97u32), (200_000, 70_001)] {
        let sorted: Vec<u32> = (0..n)
            .map(|i| (i as u64 * nkeys as u64 / n as u64) as u32)
            .collect();
        let cpu = cpu_order(&sorted, nkeys);
        assert!(cpu.iter().enumerate().all(|(i, &o)| o as usize == i));
        assert_same_order(&gpu, &mut sorter, &format!("sorted {n}"), &sorted, nkeys);
        let reversed: Vec<u32> = sorted.iter().rev().copied().collect();
        assert_same_order(
            &gpu,
            &mut sorter,
            &format!("reversed {n}"),
            &reversed,
            nkeys,
        );
    }
}

/// The keys of moving dam breaks, binned from positions advected 10 ms on from a
/// sorted state (the nearly sorted input of a real step) and in reversed particle order:
/// the GPU's permutation is the CPU's with the grid's own key count.
#[test]
fn sort_gives_the_cpu_permutation_on_a_moving_scene() {
    let Some(gpu) = gpu("sort_gives_the_cpu_permutation_on_a_moving_scene") else {
        return;
    };
    let mut sorter = SortGpu::new(&gpu);
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let mut s = moving_state(text, 50);
        let nkeys = s.grid.nkeys();
        let p = &mut s.particles;
        for (x, v) in p.pos.iter_mut().zip(&p.vel) {
            *x += *v * 0.01;
        }
        sluice_engine::run_alone(&mut Bin::default(), &mut s).unwrap();
        let keys = s.particles.key.clone();
        assert!(
            cpu_order(&keys, nkeys)
                .iter()
                .enumerate()
                .any(|(i, &o)| o as usize != i),
            "{name}: advection moved no particle to another cell"
        );
        assert_same_order(
            &gpu,
            &mut sorter,
            &format!("{name}, advected"),
            &keys,
            nkeys,
        );
        let reversed: Vec<u32> = keys.iter().rev().copied().collect();
        assert_same_order(
            &gpu,
            &mut sorter,
            &format!("{name}, reversed"),
            &reversed,
            nkeys,
        );
    }
}

/// A scene's state after `steps` steps with the given backends (sort and tabulate on
/// the GPU or not), synced back to the host.
fn run(text: &str, backends: &str, gpu: Option<GpuContext>, steps: usize) -> SimState {
    let path = std::path::Path::new("parity.ron");
    let setup = scene::build(&scene::parse(path, text).unwrap(), path).unwrap();
    let mut pipeline = sluice_systems::assemble(&setup);
    sluice_systems::apply_backends(&mut pipeline, backends).unwrap();
    if let Some(gpu) = gpu {
        pipeline.set_gpu(GpuColumns::new(gpu));
    }
    let mut sim = Simulation {
        state: setup.state,
        pipeline,
    };
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim.sync();
    sim.state
}

/// Sort and tabulate on the GPU inside a pipeline whose other systems run on the CPU,
/// from a fresh state (no order yet, so the GPU's order buffer must be sized by the
/// sort): every step downloads the order and the cell table, and the run is bit for bit
/// the all-CPU run.
#[test]
fn sort_and_tabulate_on_the_gpu_leave_a_run_unchanged() {
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let Some(gpu) = gpu("sort_and_tabulate_on_the_gpu_leave_a_run_unchanged") else {
            return;
        };
        let steps = 20;
        let cpu = run(text, "cpu", None, steps);
        let mixed = run(text, "cpu,sort=gpu,tabulate=gpu", Some(gpu), steps);
        assert_eq!(cpu.order, mixed.order, "{name}: order");
        assert_eq!(cpu.cell_begin, mixed.cell_begin, "{name}: cell_begin");
        let p = (&cpu.particles, &mixed.particles);
        assert_eq!(p.0.id, p.1.id, "{name}: ids");
        assert!(p.0.pos == p.1.pos, "{name}: positions differ");
        assert!(p.0.vel == p.1.vel, "{name}: velocities differ");
        assert!(p.0.rho == p.1.rho, "{name}: densities differ");
    }
}
