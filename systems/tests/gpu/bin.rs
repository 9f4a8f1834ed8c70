//! `bin` gives every particle the same sort key on both backends: binning multiplies by
//! the cell's inverse on either side, so the keys must be equal, faces included.

use glam::Vec3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sluice_engine::{Backend, Grid, Kind, Particles};
use sluice_systems::bin::Bin;

use crate::common::{OneStage, bare_state, gpu};

/// 20k particles of every kind, a third of them exactly on cell faces or on the
/// domain's faces, in 2D and 3D: the GPU's keys are the CPU's, each as a one-stage
/// pipeline (one GPU stage for both dimensions).
#[test]
fn bin_gives_the_same_keys_on_cpu_and_gpu() {
    let Some(ctx) = gpu("bin_gives_the_same_keys_on_cpu_and_gpu") else {
        return;
    };
    let adapter = ctx.info.name.clone();
    let mut on_gpu = OneStage::new(Bin::default(), Backend::Gpu, Some(ctx));
    for dim in [2u32, 3] {
        let (min, max) = (Vec3::new(-0.1, -0.2, -0.3), Vec3::new(1.1, 0.9, 0.7));
        let grid = Grid::new(min, max, 0.07, dim);
        let mut rng = StdRng::seed_from_u64(dim as u64);
        let n = 20_000;
        let mut p = Particles::default();
        for i in 0..n {
            let mut x = Vec3::ZERO;
            for a in 0..dim as usize {
                x[a] = match rng.random_range(0..6) {
                    0 => min[a],
                    1 => max[a],
                    2 => min[a] + grid.cell * rng.random_range(0..=grid.dims[a]) as f32,
                    _ => rng.random_range(min[a]..max[a]),
                };
            }
            let kind = match i % 7 {
                0 => Kind::EXCLUDED,
                1 | 2 => Kind::BOUNDARY,
                _ => Kind::FLUID,
            };
            p.push(kind, x, 1000.0, 0.0);
        }
        p.key = vec![u32::MAX; n];
        let s = bare_state(grid, p);
        let cpu = OneStage::new(Bin::default(), Backend::Cpu, None)
            .run(&s)
            .unwrap();
        let g = on_gpu.run(&s).unwrap();
        let (cpu, g) = (&cpu.particles.key, &g.particles.key);
        assert!(
            cpu.iter().all(|&k| k < s.grid.nkeys()),
            "{dim}D: a key unset"
        );
        let differ = (0..n).filter(|&i| cpu[i] != g[i]).count();
        assert_eq!(differ, 0, "{dim}D: {differ} of {n} keys differ ({adapter})");
    }
}
