//! `reorder` permutes every column the same way on both backends: a gather moves bits
//! and rounds nothing, so the columns must be bit-identical.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use sluice_engine::Backend;
use sluice_systems::reorder::Reorder;

use crate::common::{DAMS, gpu, moving_state, one_stage};

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A shuffled order on a mid-run 2D and 3D dam break: every column reordered on the GPU
/// holds the bits the CPU's reorder gives.
#[test]
fn reorder_permutes_the_columns_bit_for_bit_on_cpu_and_gpu() {
    for (name, scene, steps) in DAMS {
        let Some(ctx) = gpu("reorder_permutes_the_columns_bit_for_bit_on_cpu_and_gpu") else {
            return;
        };
        let mut s = moving_state(scene, steps);
        let mut rng = rand::rngs::StdRng::seed_from_u64(12);
        s.order = (0..s.particles.len() as u32).collect();
        s.order.shuffle(&mut rng);
        let cpu = one_stage(Reorder::default(), Backend::Cpu, &s, None).unwrap();
        let gpu = one_stage(Reorder::default(), Backend::Gpu, &s, Some(ctx)).unwrap();
        let (c, g) = (&cpu.particles, &gpu.particles);
        assert_ne!(c.id, s.particles.id, "{name}: the order moved nothing");
        assert_eq!(c.id, g.id, "{name}: id");
        assert_eq!(c.kind, g.kind, "{name}: kind");
        let flat = crate::common::flat;
        for (column, a, b) in [
            ("pos", flat(&c.pos), flat(&g.pos)),
            ("vel", flat(&c.vel), flat(&g.vel)),
            ("vel_prev", flat(&c.vel_prev), flat(&g.vel_prev)),
            ("rho", c.rho.clone(), g.rho.clone()),
            ("rho_prev", c.rho_prev.clone(), g.rho_prev.clone()),
            ("press", c.press.clone(), g.press.clone()),
        ] {
            assert_eq!(bits(&a), bits(&b), "{name}: {column}");
        }
    }
}
