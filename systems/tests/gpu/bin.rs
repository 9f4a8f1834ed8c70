use glam::Vec3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sluice_engine::{Grid, Kind};
use sluice_systems::bin::{bin, gpu_keys};

use crate::common::gpu;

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
        let gpu_keys = gpu_keys(&gpu, &grid, &pos, &kind);
        let differ = (0..n).filter(|&i| cpu[i] != gpu_keys[i]).count();
        assert_eq!(
            differ, 0,
            "{dim}D: {differ} of {n} keys differ ({})",
            gpu.info.name
        );
    }
}
