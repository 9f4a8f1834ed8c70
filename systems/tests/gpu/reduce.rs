//! `reduce` finds the same dt on both backends: the maxima are exact, and the dt
//! formula's square roots and divisions round within a few ulp in WGSL.

use glam::Vec3;
use sluice_engine::{Backend, Kind, StepError};
use sluice_systems::reduce::Reduce;

use crate::common::{DAMS, gpu, moving_state, one_stage};

/// On a mid-run 2D and 3D dam break, the GPU's dt is within 1e-6 (relative) of the
/// CPU's and the run's dt statistics follow it; a non-finite acceleration stops the
/// step on both, naming the same particle.
#[test]
fn reduce_finds_the_same_dt_on_cpu_and_gpu() {
    for (name, scene, steps) in DAMS {
        let Some(ctx) = gpu("reduce_finds_the_same_dt_on_cpu_and_gpu") else {
            return;
        };
        let s = moving_state(scene, steps);
        let cpu = one_stage(Reduce::default(), Backend::Cpu, &s, None).unwrap();
        let gpu = one_stage(Reduce::default(), Backend::Gpu, &s, Some(ctx)).unwrap();
        assert!(cpu.dt > 0.0 && cpu.dt.is_finite(), "{name}: dt {}", cpu.dt);
        let gap = (gpu.dt - cpu.dt).abs() / cpu.dt;
        assert!(gap <= 1e-6, "{name}: dt cpu {} gpu {}", cpu.dt, gpu.dt);
        let dt_min_gap = (gpu.stats.dt_min - cpu.stats.dt_min).abs() / cpu.stats.dt_min;
        assert!(
            dt_min_gap <= 1e-6,
            "{name}: dt_min cpu {} gpu {}",
            cpu.stats.dt_min,
            gpu.stats.dt_min
        );
        assert_eq!(gpu.stats.clamped_steps, cpu.stats.clamped_steps, "{name}");

        let mut bad = s.clone();
        let fluid = (0..bad.particles.len())
            .find(|&i| bad.particles.kind[i] == Kind::FLUID)
            .expect("a fluid particle");
        bad.particles.acc[fluid] = Vec3::new(f32::INFINITY, 0.0, 0.0);
        let ctx = crate::common::gpu(name).expect("an adapter opened above");
        let errors: Vec<String> = [(Backend::Cpu, None), (Backend::Gpu, Some(ctx))]
            .into_iter()
            .map(
                |(backend, ctx)| match one_stage(Reduce::default(), backend, &bad, ctx) {
                    Err(e @ StepError::NonFinite { .. }) => e.to_string(),
                    other => panic!("{name} on {backend}: {:?}", other.map(|s| s.dt)),
                },
            )
            .collect();
        assert_eq!(errors[0], errors[1], "{name}: the particle at fault");
    }
}
