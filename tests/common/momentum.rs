//! The fluid's total linear momentum, for conservation tests.

use sluice_engine::Simulation;

/// Total momentum, and the sum of |m v| that scales how small its drift must stay.
pub fn momentum(sim: &Simulation) -> (glam::DVec3, f64) {
    let p = &sim.state.particles;
    let m = sim.state.params.mass as f64;
    let mut total = glam::DVec3::ZERO;
    let mut scale = 0.0;
    for v in &p.vel {
        total += v.as_dvec3() * m;
        scale += v.length() as f64 * m;
    }
    (total, scale)
}
