//! `deflect` (mDBC's no-penetration correction) gives the fluid the same corrections on
//! both backends, and `integrate` and `correct` apply them alike.

use glam::Vec3;
use sluice_engine::{Backend, Kind, SimState, run_alone};
use sluice_systems::correct::Correct;
use sluice_systems::deflect::Deflect;
use sluice_systems::integrate::Integrate;

use crate::common::{
    Compared, DAMS, assert_boundary_held, assert_within, flat, gpu, motion, moving_state, one_stage,
};

/// A scene text with mDBC and the correction, and Symplectic stepping if asked.
fn deflecting(text: &str, symplectic: bool) -> String {
    let integrator = if symplectic {
        ", integrator: Symplectic"
    } else {
        ""
    };
    text.replacen(
        "run:",
        &format!("physics: (boundary: Modified, no_penetration: true{integrator}), run:"),
        1,
    )
}

/// A mid-run dam break's state with every fluid particle moved 0.3 dp towards the
/// walls at the low end of each axis (the floor, the reservoir's end and side walls),
/// nearer than the correction's 0.75 dp where it sat at rest (the neighbour list, one
/// cell of reach, still finds every wall particle within 1.25 dp), and sent towards
/// them, so that those near a wall close on it.
fn closing(text: &str, steps: usize, symplectic: bool) -> SimState {
    let mut s = moving_state(&deflecting(text, symplectic), steps);
    let down = s.params.dim as usize - 1;
    let shift = 0.3 * s.params.dp;
    for i in 0..s.particles.len() {
        if s.particles.kind[i] == Kind::FLUID {
            let mut v = Vec3::new(-0.4, -0.4, -0.4);
            v[down] = -1.0;
            s.particles.vel[i] = v;
            for k in 0..=down {
                s.particles.pos[i][k] -= shift;
            }
        }
    }
    s
}

/// How many fluid particles have a correction on some axis.
fn corrected(s: &SimState) -> usize {
    s.particles
        .deflection
        .iter()
        .zip(&s.particles.kind)
        .filter(|(d, k)| **k == Kind::FLUID && **d != Vec3::ZERO)
        .count()
}

/// On a 2D and a 3D dam break (tank walls, their edges and corners, a box in 3D) with
/// the fluid closing on the walls, the GPU's corrections are the CPU's within 1e-5 of
/// the largest (the same terms in the same order; WGSL's `length` and division are not
/// correctly rounded, and the thresholds compare against them), on the same particles,
/// and a boundary particle's entry is left as it was.
#[test]
fn deflect_agrees_on_cpu_and_gpu() {
    for (name, scene, steps) in DAMS {
        let mut s = closing(scene, steps, false);
        let sentinel = Vec3::splat(-7.5);
        s.particles.deflection.fill(sentinel);
        let Some(ctx) = gpu("deflect_agrees_on_cpu_and_gpu") else {
            return;
        };
        let cpu = one_stage(Deflect::default(), Backend::Cpu, &s, None).unwrap();
        let gpu = one_stage(Deflect::default(), Backend::Gpu, &s, Some(ctx)).unwrap();
        let (c, g) = (&cpu.particles, &gpu.particles);
        let n = corrected(&cpu);
        println!("{name}: {n} corrected");
        assert!(n >= 10, "{name}: only {n} fluid particles corrected");
        assert_eq!(corrected(&gpu), n, "{name}: corrected on the GPU");
        let columns: Vec<Compared> =
            vec![("deflection", flat(&c.deflection), flat(&g.deflection), 1e-5)];
        assert_within(name, &columns);
        for i in 0..s.particles.len() {
            if s.particles.kind[i] == Kind::BOUNDARY {
                assert_eq!(c.deflection[i], sentinel, "{name}: CPU boundary {i}");
                assert_eq!(g.deflection[i], sentinel, "{name}: GPU boundary {i}");
            }
        }
    }
}

/// The corrections of the CPU's `deflect` applied by `integrate` (Verlet, on an Euler
/// and a Verlet step) and by Symplectic's `correct`: positions and velocities agree
/// within 1e-6 of the largest on both backends, and differ from the update without the
/// correction.
#[test]
fn the_update_applies_the_correction_alike_on_cpu_and_gpu() {
    for (name, scene, steps) in DAMS {
        for symplectic in [false, true] {
            let mut s = closing(scene, steps, symplectic);
            run_alone(&mut Deflect::default(), &mut s).unwrap();
            assert!(corrected(&s) >= 10, "{name}: too few corrected");
            s.dt = 1e-4;
            for step in [0, 1] {
                if symplectic && step == 1 {
                    continue;
                }
                let Some(ctx) = gpu("the_update_applies_the_correction_alike_on_cpu_and_gpu")
                else {
                    return;
                };
                s.step = step;
                let what = format!("{name}, symplectic {symplectic}, step {step}");
                let run = |backend, ctx, on| {
                    if symplectic {
                        let update = Correct::new(false).with_deflection(on);
                        one_stage(update, backend, &s, ctx).unwrap()
                    } else {
                        let update = Integrate::new(false).with_deflection(on);
                        one_stage(update, backend, &s, ctx).unwrap()
                    }
                };
                let cpu = run(Backend::Cpu, None, true);
                let gpu = run(Backend::Gpu, Some(ctx), true);
                let plain = run(Backend::Cpu, None, false);
                assert_ne!(cpu.particles.vel, plain.particles.vel, "{what}: no change");
                assert_ne!(cpu.particles.pos, plain.particles.pos, "{what}: no change");
                assert_within(&what, &motion(&cpu.particles, &gpu.particles));
                assert_boundary_held(&what, &s, &gpu.particles, false);
            }
        }
    }
}
