//! `exclude` marks the same particles for the same reasons on both backends: the tests
//! are comparisons, exact on either side.

use glam::Vec3;
use sluice_engine::{Backend, Kind};
use sluice_systems::exclude::Exclude;

use crate::common::{DAM_2D, gpu, moving_state};

/// On a mid-run 2D dam break with three fluid particles planted to be excluded (one out
/// of the domain, one too dense, one with a velocity that is not finite), the GPU's
/// pass marks exactly those, and the step logs the same exclusions as the CPU's.
#[test]
fn exclude_marks_the_same_particles_on_cpu_and_gpu() {
    let Some(ctx) = gpu("exclude_marks_the_same_particles_on_cpu_and_gpu") else {
        return;
    };
    let mut s = moving_state(DAM_2D, 50);
    let fluid: Vec<usize> = (0..s.particles.len())
        .filter(|&i| s.particles.kind[i] == Kind::FLUID)
        .take(3)
        .collect();
    let p = &mut s.particles;
    p.pos[fluid[0]] = Vec3::new(s.params.domain_max[0] + 1.0, 0.1, 0.0);
    p.rho[fluid[1]] = 2.0 * s.params.rho_max;
    p.vel[fluid[2]] = Vec3::new(f32::NAN, 0.0, 0.0);
    let cpu = crate::common::one_stage(Exclude::default(), Backend::Cpu, &s, None).unwrap();
    let gpu = crate::common::one_stage(Exclude::default(), Backend::Gpu, &s, Some(ctx)).unwrap();
    assert_eq!(cpu.exclusions.len(), 3, "{:?}", cpu.exclusions);
    assert_eq!(gpu.exclusions, cpu.exclusions);
    assert_eq!(gpu.particles.kind, cpu.particles.kind);
    for &i in &fluid {
        assert_eq!(gpu.particles.kind[i], Kind::EXCLUDED, "particle {i}");
    }
}
