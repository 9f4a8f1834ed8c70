//! `interact` gives the same rates on both backends, each as a one-stage pipeline: the
//! same pairs in the same order, so only rounding differs (WGSL's division and square
//! root are not correctly rounded, and it may fuse multiply-adds).

use glam::Vec3;
use sluice_engine::{Backend, SimState};
use sluice_systems::interact::Interact;

use crate::common::{
    DAM_2D, DAM_3D, OneStage, assert_same_pairs, flat, gpu, moving_state, one_stage, relative_gap,
};

/// On a moving 2D and 3D dam break with XSPH and without, the fluid's accelerations,
/// density rates, largest viscous terms and XSPH velocities are within 1e-4 of each
/// one's largest value of the CPU's, and the pairs counted are the CPU's (more than 10
/// a particle). Without XSPH the twin binds a placeholder for the XSPH velocity it
/// writes beside the one for the halo order it reads: two buffers, as a dispatch may
/// not bind one both ways.
#[test]
fn interact_agrees_on_cpu_and_gpu() {
    let mut twins = Vec::new();
    for xsph in [true, false] {
        let Some(ctx) = gpu("interact_agrees_on_cpu_and_gpu") else {
            return;
        };
        twins.push((
            xsph,
            OneStage::new(Interact::new(xsph), Backend::Gpu, Some(ctx)),
        ));
    }
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let mut s = moving_state(text, 300);
        s.pairs = 0;
        let n = s.particles.len();
        s.particles.vel_move.resize(n, Vec3::ZERO);
        for (xsph, twin) in &mut twins {
            agree(twin, &format!("{name}, xsph {xsph}"), &s, *xsph);
        }
    }
}

/// One case of `interact_agrees_on_cpu_and_gpu`: the state `s`, moved and re-listed.
fn agree(twin: &mut OneStage, name: &str, s: &SimState, xsph: bool) {
    let fluid = s.fluid_range();
    let cpu = one_stage(Interact::new(xsph), Backend::Cpu, s, None).unwrap();
    let g = twin.run(s).unwrap();
    assert_same_pairs(name, cpu.pairs, g.pairs, 100 * fluid.len() as u64 / 10);
    let (c, g) = (&cpu.particles, &g.particles);
    let bound = 1e-4;
    let f = fluid;
    for (what, cpu, gpu) in [
        ("acc", flat(&c.acc[f.clone()]), flat(&g.acc[f.clone()])),
        (
            "drho",
            c.drho[f.clone()].to_vec(),
            g.drho[f.clone()].to_vec(),
        ),
        (
            "visc_max",
            c.visc_max[f.clone()].to_vec(),
            g.visc_max[f.clone()].to_vec(),
        ),
        (
            "vel_move",
            flat(&c.vel_move[f.clone()]),
            flat(&g.vel_move[f.clone()]),
        ),
    ] {
        let gap = relative_gap(&cpu, &gpu);
        assert!(
            gap < bound,
            "{name}: {what} differs by {gap:e} of its largest value"
        );
    }
}
