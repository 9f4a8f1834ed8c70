//! `confine` (the dynamic boundary condition) gives the boundary the same density rates
//! on both backends, each as a one-stage pipeline.

use sluice_engine::Backend;
use sluice_systems::confine::Confine;

use crate::common::{
    DAM_2D, DAM_3D, OneStage, assert_same_pairs, gpu, moving_state, one_stage, relative_gap,
};

/// The GPU's boundary continuity gives the CPU's density rates and pair count for the
/// boundary particles of a moving 2D and 3D dam break, and writes no
/// entry of the fluid's.
#[test]
fn confine_agrees_on_cpu_and_gpu() {
    let Some(ctx) = gpu("confine_agrees_on_cpu_and_gpu") else {
        return;
    };
    // What the GPU must leave alone: a value neither side computes.
    let sentinel = -1234.5f32;
    let mut twin = OneStage::new(Confine::default(), Backend::Gpu, Some(ctx));
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let mut s = moving_state(text, 300);
        s.pairs = 0;
        s.particles.drho.fill(sentinel);
        let boundary = s.boundary_range();
        let n = boundary.len();
        let cpu = one_stage(Confine::default(), Backend::Cpu, &s, None).unwrap();
        let g = twin.run(&s).unwrap();
        let pairs = cpu.pairs;
        // The same pairs, as in the interaction's test.
        assert_same_pairs(name, pairs, g.pairs, n as u64);
        let (c, g) = (&cpu.particles, &g.particles);
        // The same terms in the same order, so only rounding differs (WGSL's division and
        // square root are not correctly rounded, and it may fuse multiply-adds); the rate
        // is a sum with cancellation, hence a bound of the largest rate, not of each.
        let bound = 1e-4;
        let (cpu, gpu) = (&c.drho[boundary.clone()], &g.drho[boundary.clone()]);
        assert!(
            cpu.iter().all(|x| x.to_bits() != sentinel.to_bits()),
            "{name}: the CPU left a boundary drho unwritten"
        );
        assert!(
            cpu.iter().any(|x| *x != 0.0),
            "{name}: every drho is 0, nothing to compare"
        );
        let gap = relative_gap(cpu, gpu);
        assert!(
            gap < bound,
            "{name}: drho differs by {gap:e} of its largest value"
        );
        println!("{name}: {n} boundary, {pairs} pairs, drho gap {gap:e}");
        let written = g.drho[boundary.end..]
            .iter()
            .filter(|x| x.to_bits() != sentinel.to_bits())
            .count();
        assert_eq!(
            written, 0,
            "{name}: {written} fluid entries of drho written"
        );
    }
}
