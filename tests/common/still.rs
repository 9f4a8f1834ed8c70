//! Still water by the measures of issue 13, at the end of a run of the shipped tank:
//! one definition for every scheme's test, so their figures compare.

use sluice_engine::Kind;
use sluice_engine::scene::Scene;

use crate::common::simulation;

#[derive(Debug)]
pub struct Still {
    /// Largest |rho - rho_hydrostatic(y)| over fluid particles, kg/m^3.
    pub deviation: f32,
    /// Kinetic energy of the fluid, J (per metre in 2D).
    pub kinetic: f64,
    /// Mean pressure of fluid particles within 3 dp of the floor, 0.2 < x < 0.8, over
    /// rho0 g times their mean depth below the free surface.
    pub floor_ratio: f32,
}

/// Runs `scene` (a still tank, floor at y = 0) to `end` and measures it. The free
/// surface is half a spacing above the highest fluid particle, where the fluid box the
/// lattice fills ends; no fluid may have been lost.
pub fn still_water(scene: &Scene, end: f64) -> Still {
    let mut sim = simulation(scene);
    sim.run_until(end).unwrap();
    sim.sync();
    let s = &sim.state;
    let p = &s.particles;
    let (rho0, b, dp) = (s.params.rho0, s.params.tait_b, s.params.dp);
    let g = 9.81f32;
    let fluid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::FLUID).collect();
    assert_eq!(
        fluid.len(),
        s.fluid_initial,
        "fluid lost: {:?}",
        s.exclusions.first()
    );
    let surface = fluid.iter().map(|&i| p.pos[i].y).fold(f32::MIN, f32::max) + 0.5 * dp;
    let hydrostatic = |y: f32| rho0 * (1.0 + rho0 * g * (surface - y) / b).powf(1.0 / 7.0);
    let deviation = fluid
        .iter()
        .map(|&i| (p.rho[i] - hydrostatic(p.pos[i].y)).abs())
        .fold(0.0, f32::max);
    let m = s.params.mass as f64;
    let kinetic = fluid
        .iter()
        .map(|&i| 0.5 * m * p.vel[i].length_squared() as f64)
        .sum();
    let floor: Vec<usize> = fluid
        .iter()
        .copied()
        .filter(|&i| p.pos[i].y < 3.0 * dp && p.pos[i].x > 0.2 && p.pos[i].x < 0.8)
        .collect();
    assert!(floor.len() >= 40, "only {} floor particles", floor.len());
    let n = floor.len() as f32;
    let mean_p = floor.iter().map(|&i| p.press[i]).sum::<f32>() / n;
    let mean_depth = floor.iter().map(|&i| surface - p.pos[i].y).sum::<f32>() / n;
    Still {
        deviation,
        kinetic,
        floor_ratio: mean_p / (rho0 * g * mean_depth),
    }
}

/// The bar: `new` no worse than `reference` (the 2011 scheme) in density
/// deviation (times `margin`, 1 for none) and kinetic energy, and its floor within 2%
/// of hydrostatic.
pub fn assert_no_worse(new: &Still, reference: &Still, margin: f32) {
    assert!(
        new.deviation <= margin * reference.deviation,
        "density deviation {} > {margin} times the 2011 scheme's {}",
        new.deviation,
        reference.deviation
    );
    assert!(
        new.kinetic <= reference.kinetic,
        "kinetic energy {} > the 2011 scheme's {}",
        new.kinetic,
        reference.kinetic
    );
    assert!(
        (new.floor_ratio - 1.0).abs() < 0.02,
        "floor pressure {} of rho0 g depth",
        new.floor_ratio
    );
}
