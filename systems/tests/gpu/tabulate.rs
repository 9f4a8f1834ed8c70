use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sluice_systems::tabulate::{TabulateGpu, tabulate};

use crate::common::{DAM_2D, DAM_3D, gpu, moving_state};

/// Sorted keys below `nkeys` with many duplicates and long gaps (empty cells), from no
/// keys to 300k and key counts up to past 2^20: the GPU's cell table is the CPU's, entry
/// for entry, the total included.
#[test]
fn tabulate_gives_the_cpu_table_on_random_keys() {
    let Some(gpu) = gpu("tabulate_gives_the_cpu_table_on_random_keys") else {
        return;
    };
    let table = TabulateGpu::new(&gpu);
    let mut rng = StdRng::seed_from_u64(11);
    let cases: &[(usize, &[u32])] = &[
        (0, &[1, 1_000]),
        (1, &[1, 70_001]),
        (777, &[3, 64, 65]),
        (65_537, &[70_001]),
        (300_000, &[5_000, (1 << 20) + 5]),
    ];
    for &(n, nkeys) in cases {
        for &nkeys in nkeys {
            let values: Vec<u32> = (0..(n / 20).max(1))
                .map(|_| rng.random_range(0..nkeys))
                .chain([0, nkeys - 1])
                .collect();
            let mut keys: Vec<u32> = (0..n)
                .map(|_| values[rng.random_range(0..values.len())])
                .collect();
            keys.sort_unstable();
            let mut cpu = vec![0; nkeys as usize + 1];
            tabulate(&keys, &mut cpu);
            let gpu_table = table.cell_begin(&gpu, &keys, nkeys);
            assert_eq!(gpu_table.len(), cpu.len());
            let differ = (0..cpu.len()).filter(|&k| cpu[k] != gpu_table[k]).count();
            assert_eq!(
                differ,
                0,
                "n {n}, nkeys {nkeys}: {differ} of {} entries differ, first at {:?}",
                cpu.len(),
                (0..cpu.len()).find(|&k| cpu[k] != gpu_table[k])
            );
            assert_eq!(
                gpu_table[nkeys as usize], n as u32,
                "n {n}, nkeys {nkeys}: total"
            );
        }
    }
}

/// The sorted keys of moving dam breaks: the GPU's cell table is the one the CPU built
/// for the state, so its fluid and boundary ranges are the CPU's.
#[test]
fn tabulate_gives_the_cpu_table_on_a_moving_scene() {
    let Some(gpu) = gpu("tabulate_gives_the_cpu_table_on_a_moving_scene") else {
        return;
    };
    let table = TabulateGpu::new(&gpu);
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let s = moving_state(text, 50);
        let gpu_table = table.cell_begin(&gpu, &s.particles.key, s.grid.nkeys());
        assert!(
            s.fluid_range().len() > 1_000,
            "{name}: fluid {:?}",
            s.fluid_range()
        );
        assert!(gpu_table == s.cell_begin, "{name}: the cell tables differ");
    }
}
