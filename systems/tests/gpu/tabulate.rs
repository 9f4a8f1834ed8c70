//! `tabulate` gives the same cell table on both backends, each as a one-stage
//! pipeline: counts of sorted keys, exact on either side.

use rand::SeedableRng;
use rand::rngs::StdRng;
use sluice_engine::Backend;
use sluice_systems::tabulate::Tabulate;

use crate::common::{
    DAM_2D, DAM_3D, OneStage, assert_same_entries, keyed, moving_state, repeating_keys,
};

/// Sorted keys below `nkeys` with many duplicates and long gaps (empty cells), from no
/// keys to 300k and key counts up to past 2^20: the GPU's cell table is the CPU's, entry
/// for entry, the total included.
#[test]
fn tabulate_gives_the_cpu_table_on_random_keys() {
    let test = "tabulate_gives_the_cpu_table_on_random_keys";
    let Some(mut table) = OneStage::on_gpu(test, Tabulate::default()) else {
        return;
    };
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
            let mut keys = repeating_keys(&mut rng, n, nkeys);
            keys.sort_unstable();
            let s = keyed(&keys, nkeys);
            let cpu = OneStage::new(Tabulate::default(), Backend::Cpu, None)
                .run(&s)
                .unwrap()
                .cell_begin;
            let gpu_table = table.run(&s).unwrap().cell_begin;
            let case = format!("n {n}, nkeys {nkeys}");
            assert_same_entries(&case, &cpu, &gpu_table);
            assert_eq!(gpu_table[nkeys as usize], n as u32, "{case}: total");
        }
    }
}

/// The sorted keys of moving dam breaks: the GPU's cell table is the one the CPU built
/// for the state, so its fluid and boundary ranges are the CPU's.
#[test]
fn tabulate_gives_the_cpu_table_on_a_moving_scene() {
    let test = "tabulate_gives_the_cpu_table_on_a_moving_scene";
    let Some(mut table) = OneStage::on_gpu(test, Tabulate::default()) else {
        return;
    };
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let s = moving_state(text, 50);
        assert!(
            s.fluid_range().len() > 1_000,
            "{name}: fluid {:?}",
            s.fluid_range()
        );
        // The table handed to the GPU holds nothing it could leave in place.
        let mut blank = s.clone();
        blank.cell_begin.fill(u32::MAX);
        let gpu_table = table.run(&blank).unwrap().cell_begin;
        assert!(gpu_table == s.cell_begin, "{name}: the cell tables differ");
    }
}
