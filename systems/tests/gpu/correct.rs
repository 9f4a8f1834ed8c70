//! `correct` takes the same particles from the half step to the same state n+1 on both
//! backends, with XSPH and without.

use sluice_engine::{Backend, Kind};
use sluice_systems::correct::Correct;

use crate::common::{DAM_2D, DAM_3D, flat, gpu, moving_state, one_stage, relative_gap};
use crate::predict::symplectic;

/// On a mid-run Symplectic 2D and 3D dam break (its last step's state n as the saved
/// state), each column the corrector writes is within 1e-6 of its largest magnitude of
/// the CPU's and the pressure within 1e-5; XSPH changes the positions on both.
#[test]
fn correct_agrees_on_cpu_and_gpu() {
    for (name, scene, steps) in [("2D", DAM_2D, 50), ("3D", DAM_3D, 20)] {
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
            for (column, a, b, bound) in [
                ("pos", flat(&c.pos), flat(&g.pos), 1e-6),
                ("vel", flat(&c.vel), flat(&g.vel), 1e-6),
                ("rho", c.rho.clone(), g.rho.clone(), 1e-6),
                ("press", c.press.clone(), g.press.clone(), 1e-5),
            ] {
                let gap = relative_gap(&a, &b);
                assert!(gap <= bound, "{what}: {column} apart by {gap}");
            }
            for (i, k) in s.particles.kind.iter().enumerate() {
                if *k == Kind::BOUNDARY {
                    assert_eq!(g.pos[i], s.particles.pos[i], "{what}: boundary {i} moved");
                    assert!(g.rho[i] >= s.params.rho0, "{what}: boundary {i} below rho0");
                }
            }
            positions.push(g.pos.clone());
        }
        assert_ne!(positions[0], positions[1], "{name}: XSPH changed nothing");
    }
}
