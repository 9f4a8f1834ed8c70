//! `integrate` advances the same particles to the same state on both backends, on an
//! Euler and on a Verlet step: the update is a few multiply-adds per particle, which
//! WGSL may fuse, and the EOS a `pow`, which is not correctly rounded.

use sluice_engine::Backend;
use sluice_systems::integrate::Integrate;

use crate::common::{
    DAMS, assert_boundary_held, assert_within, flat, gpu, motion, moving_state, one_stage,
};

/// On a mid-run 2D and 3D dam break, each column the step writes is within 1e-6 of its
/// largest magnitude of the CPU's (positions, velocities, densities) and the pressure
/// within 1e-5; boundary particles are left as they are on both.
#[test]
fn integrate_agrees_on_cpu_and_gpu() {
    for (name, scene, steps) in DAMS {
        let s = moving_state(scene, steps);
        for step in [0, 1] {
            let Some(ctx) = gpu("integrate_agrees_on_cpu_and_gpu") else {
                return;
            };
            let mut s = s.clone();
            s.step = step;
            let euler = s.is_euler_step();
            assert_eq!(euler, step == 0, "{name}: step {step}");
            let cpu = one_stage(Integrate::new(false), Backend::Cpu, &s, None).unwrap();
            let gpu = one_stage(Integrate::new(false), Backend::Gpu, &s, Some(ctx)).unwrap();
            let (c, g) = (&cpu.particles, &gpu.particles);
            let what = format!("{name}, euler {euler}");
            assert_ne!(c.pos, s.particles.pos, "{what}: nothing moved");
            let mut columns = motion(c, g);
            columns.push(("vel_prev", flat(&c.vel_prev), flat(&g.vel_prev), 1e-6));
            columns.push(("rho_prev", c.rho_prev.clone(), g.rho_prev.clone(), 1e-6));
            assert_within(&what, &columns);
            assert_boundary_held(&what, &s, g, false);
        }
    }
}
