//! Symplectic's two reductions keep the same dt on both backends: the predictor's
//! takes the step's dt from the last step and leaves its own for the next, the
//! corrector's lowers that to its own where smaller.

use sluice_engine::{Backend, SimState};
use sluice_systems::reduce::{Reduce, Role};

use crate::common::{DAMS, gpu, moving_state, one_stage};
use crate::predict::symplectic;

fn near(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-6 * a.abs()
}

/// On a mid-run Symplectic 2D and 3D dam break: the predictor's step dt is the saved
/// one exactly, and `dt_next` is within 1e-6 (relative) on both, for either role, with
/// the corrector's taken both where it lowers `dt_next` and where it does not.
#[test]
fn both_halves_find_the_same_dt_on_cpu_and_gpu() {
    for (name, scene, steps) in DAMS {
        let s = moving_state(&symplectic(scene), steps);
        let run = |role, s: &SimState| -> [SimState; 2] {
            let ctx = gpu("both_halves_find_the_same_dt_on_cpu_and_gpu").expect("an adapter");
            let cpu = one_stage(Reduce::symplectic(role, None), Backend::Cpu, s, None).unwrap();
            let gpu = one_stage(Reduce::symplectic(role, None), Backend::Gpu, s, Some(ctx));
            [cpu, gpu.unwrap()]
        };
        if gpu("both_halves_find_the_same_dt_on_cpu_and_gpu").is_none() {
            return;
        }
        let [c, g] = run(Role::Predictor, &s);
        assert_eq!(
            (c.dt, g.dt),
            (s.dt_next, s.dt_next),
            "{name}: the step's dt"
        );
        assert!(
            near(c.dt_next, g.dt_next),
            "{name}: {} {}",
            c.dt_next,
            g.dt_next
        );
        assert_eq!(g.stats.dt_min, c.stats.dt_min, "{name}");
        for scale in [0.5, 2.0] {
            let mut t = s.clone();
            t.dt_next = c.dt_next * scale;
            let [c2, g2] = run(Role::Corrector, &t);
            assert!(
                near(c2.dt_next, g2.dt_next),
                "{name}: x{scale}: {} {}",
                c2.dt_next,
                g2.dt_next
            );
            assert_eq!(
                c2.dt_next,
                (c.dt_next * scale).min(c.dt_next),
                "{name}: x{scale}"
            );
            assert_eq!(
                (c2.dt, g2.dt),
                (s.dt, s.dt),
                "{name}: the corrector keeps dt"
            );
        }
    }
}
