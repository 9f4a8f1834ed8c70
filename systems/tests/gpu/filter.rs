//! `filter` (Shepard) gives the same fluid densities and pressures on both backends,
//! each as a one-stage pipeline.

use sluice_engine::Backend;
use sluice_engine::params::GAMMA;
use sluice_systems::filter::Filter;

use crate::common::{DAM_2D, DAM_3D, OneStage, gpu, moving_state, one_stage, relative_gap};

/// The GPU's Shepard filter gives the CPU's fluid densities, and pressures that follow
/// them through the EOS, on a moving 2D and 3D dam break; it leaves every other entry of
/// the density and pressure columns (the boundary's) as it found them. One twin serves
/// both scenes (one GPU stage), so its scratch column is also regrown for the larger one.
#[test]
fn filter_agrees_on_cpu_and_gpu() {
    let Some(ctx) = gpu("filter_agrees_on_cpu_and_gpu") else {
        return;
    };
    // Both sides sum the same terms in the same order, so only rounding differs: WGSL's
    // division and square root are not correctly rounded and it may fuse multiply-adds.
    // The numerator and denominator are sums of some 20 to 60 positive terms, each off by
    // a few ulp at most, so their ratio is within about 1e-5 of itself; the filter moves
    // densities by some 1e-3 of their value, which a shader doing nothing would miss by.
    let rho_bound = 2e-5;
    let mut twin = OneStage::new(Filter::new(1), Backend::Gpu, Some(ctx));
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        // 300 steps in: a filter of every step is due.
        let s = moving_state(text, 300);
        let fluid = s.fluid_range();
        let p = &s.particles;
        let cpu = one_stage(Filter::new(1), Backend::Cpu, &s, None).unwrap();
        let rho = cpu.particles.rho[fluid.clone()].to_vec();
        let press = cpu.particles.press[fluid.clone()].to_vec();
        let g = twin.run(&s).unwrap().particles;
        let (g_rho, g_press) = (g.rho, g.press);

        let moved = relative_gap(&rho, &p.rho[fluid.clone()]);
        assert!(
            moved > 10.0 * rho_bound,
            "{name}: the filter moves densities by only {moved:e} of the largest"
        );
        let rho_gap = relative_gap(&rho, &g_rho[fluid.clone()]);
        assert!(
            rho_gap < rho_bound,
            "{name}: densities differ by {rho_gap:e} of the largest"
        );

        // dP/drho = GAMMA B x^6 / rho0 (x = rho / rho0): the density gap moves the
        // pressure by up to that slope times it; the EOS's own division, within 3 ulp of
        // the CPU's, adds up to 7 x 3 ulp of B x^7. Twice the sum, of the largest pressure.
        let (rho0, b) = (s.params.rho0, s.params.tait_b);
        let rho_max = rho.iter().fold(0f32, |m, x| m.max(x.abs()));
        let press_max = press.iter().fold(0f32, |m, x| m.max(x.abs()));
        let x = rho_max / rho0;
        let slope = GAMMA * b / rho0 * x.powi(6);
        let eos = 21.0 * f32::EPSILON * b * x.powi(7);
        let press_bound = 2.0 * (slope * rho_gap * rho_max + eos) / press_max;
        let press_gap = relative_gap(&press, &g_press[fluid.clone()]);
        assert!(
            press_gap < press_bound,
            "{name}: pressures differ by {press_gap:e} of the largest (bound {press_bound:e})"
        );

        let untouched = |gpu: &[f32], host: &[f32]| {
            (0..p.len())
                .filter(|i| !fluid.contains(i) && gpu[*i].to_bits() != host[*i].to_bits())
                .count()
        };
        assert!(
            fluid.start > 0,
            "{name}: no boundary particles to leave alone"
        );
        assert_eq!(
            untouched(&g_rho, &p.rho),
            0,
            "{name}: densities outside the fluid changed"
        );
        assert_eq!(
            untouched(&g_press, &p.press),
            0,
            "{name}: pressures outside the fluid changed"
        );
        println!(
            "{name}: {} fluid, moved {moved:e}, rho gap {rho_gap:e}, press gap {press_gap:e} (bound {press_bound:e})",
            fluid.len()
        );
    }
}
