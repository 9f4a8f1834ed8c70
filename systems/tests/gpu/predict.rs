//! `predict` advances the same particles to the same half step on both backends, and
//! saves the same state n: a few multiply-adds per particle, which WGSL may fuse, and
//! the EOS a `pow`, which is not correctly rounded.

use sluice_engine::Backend;
use sluice_systems::predict::Predict;

use crate::common::{
    DAMS, assert_boundary_held, assert_within, gpu, motion, moving_state, one_stage,
};

/// A shared scene text with Symplectic stepping.
pub fn symplectic(scene: &str) -> String {
    scene.replacen("run:", "physics: (integrator: Symplectic), run:", 1)
}

/// On a mid-run Symplectic 2D and 3D dam break, each column the predictor writes is
/// within 1e-6 of its largest magnitude of the CPU's and the pressure within 1e-5;
/// state n is saved exactly and boundary particles do not move.
#[test]
fn predict_agrees_on_cpu_and_gpu() {
    for (name, scene, steps) in DAMS {
        let Some(ctx) = gpu("predict_agrees_on_cpu_and_gpu") else {
            return;
        };
        let s = moving_state(&symplectic(scene), steps);
        let cpu = one_stage(Predict::default(), Backend::Cpu, &s, None).unwrap();
        let gpu = one_stage(Predict::default(), Backend::Gpu, &s, Some(ctx)).unwrap();
        let (c, g) = (&cpu.particles, &gpu.particles);
        assert_ne!(c.pos, s.particles.pos, "{name}: nothing moved");
        let fluid = cpu.fluid_range();
        assert_eq!(c.pos_prev[fluid.clone()], s.particles.pos[fluid.clone()]);
        assert_eq!(g.pos_prev[fluid.clone()], s.particles.pos[fluid.clone()]);
        assert_eq!(g.vel_prev[fluid.clone()], s.particles.vel[fluid]);
        assert_eq!(g.rho_prev, s.particles.rho, "{name}: rho^n saved");
        assert_within(name, &motion(c, g));
        assert_boundary_held(name, &s, g, true);
    }
}
