use sluice_systems::confine::{confine, gpu_rates};

use crate::common::{DAM_2D, DAM_3D, gpu, moving_state, relative_gap};

/// The GPU's boundary continuity gives the CPU's density rates, largest viscous terms and
/// pair count for the boundary particles of a moving 2D and 3D dam break, and writes no
/// entry of the fluid's.
#[test]
fn confine_agrees_on_cpu_and_gpu() {
    let Some(gpu) = gpu("confine_agrees_on_cpu_and_gpu") else {
        return;
    };
    // What the GPU must leave alone: a value neither side computes.
    let sentinel = -1234.5f32;
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let mut s = moving_state(text, 300);
        s.particles.drho.fill(sentinel);
        s.particles.visc_max.fill(sentinel);
        let boundary = s.boundary_range();
        let p = &s.particles;
        let cols = sluice_systems::confine::Columns {
            pos: &p.pos,
            vel: &p.vel,
            key: &p.key,
        };
        let n = boundary.len();
        let (mut drho, mut visc) = (vec![0.0; n], vec![0.0; n]);
        let pairs = confine(
            &s.params,
            &s.grid,
            &s.cell_begin,
            &cols,
            &mut drho,
            &mut visc,
        );
        let g = gpu_rates(&gpu, &s);

        // The same pairs: one could only flip where its r^2 lies within an ulp of 4h^2
        // (the GPU may fuse the multiply-adds of r^2), as in the interaction's test.
        assert!(pairs > n as u64, "{name}: too few pairs ({pairs})");
        assert!(
            pairs.abs_diff(g.pairs) <= pairs / 100_000,
            "{name}: pairs {pairs} vs {}",
            g.pairs
        );
        // The same terms in the same order, so only rounding differs (WGSL's division and
        // square root are not correctly rounded, and it may fuse multiply-adds); the rate
        // is a sum with cancellation, hence a bound of the largest rate, not of each.
        let bound = 1e-4;
        for (what, cpu, gpu) in [
            ("drho", &drho, &g.drho[boundary.clone()]),
            ("visc_max", &visc, &g.visc_max[boundary.clone()]),
        ] {
            assert!(
                cpu.iter().any(|x| *x != 0.0),
                "{name}: every {what} is 0, nothing to compare"
            );
            let gap = relative_gap(cpu, gpu);
            assert!(
                gap < bound,
                "{name}: {what} differs by {gap:e} of its largest value"
            );
            println!("{name}: {n} boundary, {pairs} pairs, {what} gap {gap:e}");
        }
        for (what, column) in [("drho", &g.drho), ("visc_max", &g.visc_max)] {
            let written = column[boundary.end..]
                .iter()
                .filter(|x| x.to_bits() != sentinel.to_bits())
                .count();
            assert_eq!(
                written, 0,
                "{name}: {written} fluid entries of {what} written"
            );
        }
    }
}
