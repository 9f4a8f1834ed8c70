//! A stirred blob of fluid and its total linear momentum, for conservation tests.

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

/// A 2D blob of fluid with no gravity and no walls at `dp`, with `physics` added to its
/// physics and `run` to its run, set stirring (`stir`).
pub fn stirred_blob(dp: f32, physics: &str, run: &str) -> Simulation {
    let scene = crate::common::parse(&format!(
        "Scene(
            name: \"blob\",
            dimension: 2,
            domain: (min: [-1.0, -1.0], max: [2.0, 2.0]),
            resolution: Dp({dp}),
            physics: (gravity: Some([0.0, 0.0]), sound_speed: Some(20.0){physics}),
            bodies: [Fluid(min: [0.0, 0.0], max: [0.6, 0.4])],
            run: (end_time: 1.0{run}),
        )"
    ));
    let mut sim = crate::common::simulation(&scene);
    stir(&mut sim);
    sim
}

/// Sets every particle moving in a swirl plus a drift (state n-1 alike): non-zero
/// momentum, strong compression and shear.
pub fn stir(sim: &mut Simulation) {
    let p = &mut sim.state.particles;
    for i in 0..p.len() {
        let x = p.pos[i];
        p.vel[i] = glam::Vec3::new(0.3 - (x.y - 0.2) * 4.0, (x.x - 0.3) * 4.0, 0.0);
        p.vel_prev[i] = p.vel[i];
    }
}
