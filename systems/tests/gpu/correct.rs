//! `correct` takes the same particles from the half step to the same state n+1 on both
//! backends, with XSPH and without.

use sluice_engine::Backend;
use sluice_systems::correct::Correct;

use crate::common::{
    DAMS, assert_boundary_held, assert_within, gpu, motion, moving_state, one_stage,
};
use crate::predict::symplectic;

/// On a mid-run Symplectic 2D and 3D dam break (its last step's state n as the saved
/// state), each column the corrector writes is within 1e-6 of its largest magnitude of
/// the CPU's and the pressure within 1e-5; XSPH changes the positions on both.
#[test]
fn correct_agrees_on_cpu_and_gpu() {
    for (name, scene, steps) in DAMS {
        let s = moving_state(&symplectic(scene), steps);
        let mut positions = Vec::new();
        for xsph in [false, true] {
            let Some(ctx) = gpu("correct_agrees_on_cpu_and_gpu") else {
                return;
            };
            let cpu = one_stage(Correct::new(xsph), Backend::Cpu, &s, None).unwrap();
            let gpu = one_stage(Correct::new(xsph), Backend::Gpu, &s, Some(ctx)).unwrap();
            let (c, g) = (&cpu.particles, &gpu.particles);
            let what = format!("{name}, xsph {xsph}");
            assert_ne!(c.pos, s.particles.pos, "{what}: nothing moved");
            assert_within(&what, &motion(c, g));
            assert_boundary_held(&what, &s, g, true);
            positions.push(g.pos.clone());
        }
        assert_ne!(positions[0], positions[1], "{name}: XSPH changed nothing");
    }
}
