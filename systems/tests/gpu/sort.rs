//! `sort` gives the same permutation on both backends, each as a one-stage pipeline:
//! a radix sort then an order by id within each key on the GPU, a counting sort and the
//! same order by id on the CPU. `(key, id)` is unique, so the orders must be equal entry
//! for entry.

use rand::SeedableRng;
use rand::rngs::StdRng;
use sluice_engine::gpu::{GpuColumns, GpuContext};
use sluice_engine::{Backend, SimState};
use sluice_systems::bin::Bin;
use sluice_systems::sort::Sort;

use crate::common::{
    DAM_2D, DAM_3D, OneStage, assembled, assert_same_entries, gpu, keyed, moving_state, one_stage,
    repeating_keys,
};

fn cpu_order(keys: &[u32], nkeys: u32) -> Vec<u32> {
    let s = one_stage(Sort::default(), Backend::Cpu, &keyed(keys, nkeys), None).unwrap();
    s.order
}

/// Asserts the GPU's permutation is the CPU's, entry for entry.
fn assert_same_order(on_gpu: &mut OneStage, case: &str, keys: &[u32], nkeys: u32) {
    let gpu_order = on_gpu.run(&keyed(keys, nkeys)).unwrap().order;
    assert_eq!(gpu_order.len(), keys.len(), "{case}: length");
    assert_same_entries(case, &cpu_order(keys, nkeys), &gpu_order);
}

/// Sort on the GPU, one stage kept for every case (its buffers regrown as they come).
fn gpu_sort(test: &str) -> Option<OneStage> {
    OneStage::on_gpu(test, Sort::default())
}

/// Random keys with many duplicates, from no keys to 1.1M and from one digit pass
/// (nkeys <= 256) to four (nkeys > 2^24): the radix sort's permutation is the stable
/// counting sort's exactly. The sizes straddle a tile (256 keys); past 1M keys the
/// histogram's block sums take more than one chunk of the single-workgroup scan. The
/// key counts straddle the digit boundaries, and one key value only is the degenerate
/// case where every pass leaves the order alone.
#[test]
fn sort_gives_the_cpu_permutation_on_random_keys() {
    let Some(mut sorter) = gpu_sort("sort_gives_the_cpu_permutation_on_random_keys") else {
        return;
    };
    let mut rng = StdRng::seed_from_u64(7);
    let cases: &[(usize, &[u32])] = &[
        (0, &[1, 300]),
        (1, &[1, 70_000]),
        (2, &[2]),
        (255, &[255]),
        (256, &[257]),
        (257, &[(1 << 16) - 1]),
        (4_099, &[(1 << 16) + 1, 1]),
        (65_537, &[300, (1 << 20) - 1]),
        (300_000, &[5_000, 70_001, (1 << 24) + 1]),
        (1_100_000, &[70_001]),
    ];
    for &(n, nkeys) in cases {
        for &nkeys in nkeys {
            let keys = repeating_keys(&mut rng, n, nkeys);
            let case = format!("n {n}, nkeys {nkeys}");
            assert_same_order(&mut sorter, &case, &keys, nkeys);
        }
    }
}

/// Already sorted and reverse-sorted keys (with runs of equal keys, their ids in no
/// order): the CPU orders each run by id (the last key's keeps the input order), and
/// the GPU must do the same.
#[test]
fn sort_gives_the_cpu_permutation_on_sorted_and_reversed_keys() {
    let test = "sort_gives_the_cpu_permutation_on_sorted_and_reversed_keys";
    let Some(mut sorter) = gpu_sort(test) else {
        return;
    };
    for (n, nkeys) in [(1_000usize, 97u32), (200_000, 70_001)] {
        let sorted: Vec<u32> = (0..n)
            .map(|i| (i as u64 * nkeys as u64 / n as u64) as u32)
            .collect();
        let cpu = cpu_order(&sorted, nkeys);
        let s = keyed(&sorted, nkeys);
        let (ids, last) = (&s.particles.id, s.grid.nkeys() - 1);
        assert!(cpu.windows(2).all(|w| {
            let (a, b) = (w[0] as usize, w[1] as usize);
            let same = sorted[a] == sorted[b];
            sorted[a] < sorted[b] || (same && (ids[a] < ids[b] || sorted[a] == last && a < b))
        }));
        let reversed: Vec<u32> = sorted.iter().rev().copied().collect();
        for (case, keys) in [("sorted", &sorted), ("reversed", &reversed)] {
            assert_same_order(&mut sorter, &format!("{case} {n}"), keys, nkeys);
        }
    }
}

/// The keys of moving dam breaks, binned from positions advected 10 ms on from a
/// sorted state (the nearly sorted input of a real step) and in reversed particle order:
/// the GPU's permutation is the CPU's with the grid's own key count.
#[test]
fn sort_gives_the_cpu_permutation_on_a_moving_scene() {
    let Some(mut sorter) = gpu_sort("sort_gives_the_cpu_permutation_on_a_moving_scene") else {
        return;
    };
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
        let reversed: Vec<u32> = keys.iter().rev().copied().collect();
        for (case, keys) in [("advected", &keys), ("reversed", &reversed)] {
            assert_same_order(&mut sorter, &format!("{name}, {case}"), keys, nkeys);
        }
    }
}

/// A scene's state after `steps` steps with the given backends (sort and tabulate on
/// the GPU or not), synced back to the host.
fn run(text: &str, backends: &str, gpu: Option<GpuContext>, steps: usize) -> SimState {
    let mut sim = assembled(text);
    sluice_systems::apply_backends(&mut sim.pipeline, backends).unwrap();
    if let Some(gpu) = gpu {
        sim.pipeline.set_gpu(GpuColumns::new(gpu));
    }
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
