use glam::Vec3;

use crate::common::{DAM_2D, DAM_3D, flat, gpu, moving_state, relative_gap};

#[test]
fn interact_agrees_on_cpu_and_gpu() {
    let Some(gpu) = gpu("interact_agrees_on_cpu_and_gpu") else {
        return;
    };
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let s = moving_state(text, 300);
        let fluid = s.fluid_range();
        let p = &s.particles;
        let cols = sluice_systems::interact::Columns {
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
