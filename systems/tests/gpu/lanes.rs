//! The vectorised `interact` against the scalar loop it is written from, at every lane
//! width this CPU has: the same pairs exactly (the hit compression keeps every hit and
//! nothing else), and rates that differ only by the order of the sums; `confine`,
//! `filter` and `mirror` too.

use glam::Vec3;
use sluice_engine::scene::DiffusionKind;
use sluice_engine::{Backend, Lanes, SimState};
use sluice_systems::confine::Confine;
use sluice_systems::filter::Filter;
use sluice_systems::interact::{DiffusionRule, Interact};
use sluice_systems::mirror::Mirror;

use crate::common::{DAM_2D, DAM_3D, flat, moving_state, one_stage, relative_gap};
use crate::mirror::modified_state;

/// `interact` alone on `s` at `lanes`.
fn rates(s: &SimState, lanes: Lanes, xsph: bool, rule: Option<DiffusionRule>) -> SimState {
    let mut s = s.clone();
    s.lanes = lanes;
    s.pairs = 0;
    let system = Interact::new(xsph).with_diffusion(rule);
    one_stage(system, Backend::Cpu, &s, None).unwrap()
}

/// On a moving 2D and 3D dam break, with XSPH and without, with each density diffusion
/// and without: every lane width counts the scalar loop's pairs exactly, and its
/// accelerations, density rates (and the diffusion term alone), largest viscous terms
/// and XSPH velocities are within 1e-5 of the largest of each (f32 sums of ~100 terms
/// in another order; measured: up to 3.2e-6, the density rate in 3D with AVX2).
#[test]
fn every_lane_width_computes_the_scalar_loops_pairs() {
    let wide: Vec<Lanes> = Lanes::on_this_cpu()
        .into_iter()
        .filter(|&l| l != Lanes::Scalar)
        .collect();
    if wide.is_empty() {
        println!(
            "SKIPPED every_lane_width_computes_the_scalar_loops_pairs: this CPU has no vector lanes"
        );
        return;
    }
    let rules = [
        None,
        Some(DiffusionRule::of(DiffusionKind::MolteniColagrossi, true)),
        Some(DiffusionRule::of(DiffusionKind::Fourtakas, false)),
        Some(DiffusionRule::of(DiffusionKind::FourtakasFull, false)),
    ];
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let mut s = moving_state(text, 300);
        s.params = s.params.with_density_diffusion(0.1, true);
        let n = s.particles.len();
        s.particles.vel_move.resize(n, Vec3::ZERO);
        let f = s.fluid_range();
        for xsph in [false, true] {
            for rule in rules {
                let want = rates(&s, Lanes::Scalar, xsph, rule);
                let plain = rates(&s, Lanes::Scalar, xsph, None);
                assert!(want.pairs > 10 * f.len() as u64, "{name}: {}", want.pairs);
                for &lanes in &wide {
                    let got = rates(&s, lanes, xsph, rule);
                    let got_plain = rates(&s, lanes, xsph, None);
                    let case = format!("{name}, {lanes}, xsph {xsph}, {rule:?}");
                    assert_eq!(got.pairs, want.pairs, "{case}: pairs");
                    let (w, g) = (&want.particles, &got.particles);
                    let term = |x: &SimState, without: &SimState| -> Vec<f32> {
                        x.particles.drho[f.clone()]
                            .iter()
                            .zip(&without.particles.drho[f.clone()])
                            .map(|(a, b)| a - b)
                            .collect()
                    };
                    let mut checks = vec![
                        ("acc", flat(&w.acc[f.clone()]), flat(&g.acc[f.clone()])),
                        (
                            "drho",
                            w.drho[f.clone()].to_vec(),
                            g.drho[f.clone()].to_vec(),
                        ),
                        (
                            "visc_max",
                            w.visc_max[f.clone()].to_vec(),
                            g.visc_max[f.clone()].to_vec(),
                        ),
                    ];
                    if rule.is_some() {
                        checks.push(("diffusion", term(&want, &plain), term(&got, &got_plain)));
                    }
                    if xsph {
                        checks.push((
                            "vel_move",
                            flat(&w.vel_move[f.clone()]),
                            flat(&g.vel_move[f.clone()]),
                        ));
                    }
                    for (what, a, b) in checks {
                        let d = relative_gap(&a, &b);
                        assert!(d < 1e-5, "{case}: {what} differs by {d:e} of its largest");
                    }
                }
            }
        }
    }
}

/// `confine` likewise: the boundary's density rates at every lane width within 1e-5 of
/// the largest of the scalar loop's, over the same pairs.
#[test]
fn every_lane_width_confines_as_the_scalar_loop() {
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let s = moving_state(text, 300);
        let walls = s.boundary_range();
        let run = |lanes| {
            let mut s = s.clone();
            s.lanes = lanes;
            s.pairs = 0;
            one_stage(Confine::default(), Backend::Cpu, &s, None).unwrap()
        };
        let want = run(Lanes::Scalar);
        assert!(want.pairs > walls.len() as u64, "{name}: {}", want.pairs);
        for lanes in Lanes::on_this_cpu() {
            let got = run(lanes);
            assert_eq!(got.pairs, want.pairs, "{name}, {lanes}: pairs");
            let d = relative_gap(
                &want.particles.drho[walls.clone()],
                &got.particles.drho[walls.clone()],
            );
            assert!(
                d < 1e-5,
                "{name}, {lanes}: drho differs by {d:e} of its largest"
            );
        }
    }
}

/// The Shepard filter likewise: the fluid's filtered densities at every lane width
/// within 1e-6 of the scalar loop's (a ratio of two sums, each over the same neighbours,
/// self included).
#[test]
fn every_lane_width_filters_as_the_scalar_loop() {
    for (name, text) in [("2D dam break", DAM_2D), ("3D dam break", DAM_3D)] {
        let s = moving_state(text, 300);
        let f = s.fluid_range();
        let run = |lanes| {
            let mut s = s.clone();
            s.lanes = lanes;
            one_stage(Filter::new(1), Backend::Cpu, &s, None).unwrap()
        };
        let want = run(Lanes::Scalar);
        let moved = relative_gap(&s.particles.rho[f.clone()], &want.particles.rho[f.clone()]);
        assert!(
            moved > 1e-5,
            "{name}: the filter changed nothing ({moved:e})"
        );
        for lanes in Lanes::on_this_cpu() {
            let got = run(lanes);
            let d = relative_gap(
                &want.particles.rho[f.clone()],
                &got.particles.rho[f.clone()],
            );
            assert!(
                d < 1e-6,
                "{name}, {lanes}: rho differs by {d:e} of its largest"
            );
        }
    }
}

/// `mirror` (mDBC) likewise, on walls reset to rho0: the boundary densities at every
/// lane width within 4e-6 of the largest of the scalar loop's (measured up to 2.0e-6,
/// about 33 ulps of 1000 kg/m^3: the ghost's sums are added in another order, and the
/// corrected kernel's solve amplifies the rounding), and moved from rho0 by far more.
#[test]
fn every_lane_width_mirrors_as_the_scalar_loop() {
    for (name, text, steps) in [("2D", DAM_2D, 200), ("3D", DAM_3D, 60)] {
        let mut s = modified_state(text, steps);
        let walls = s.boundary_range();
        s.particles.rho[walls.clone()].fill(s.params.rho0);
        let run = |lanes| {
            let mut s = s.clone();
            s.lanes = lanes;
            one_stage(Mirror::default(), Backend::Cpu, &s, None).unwrap()
        };
        let want = run(Lanes::Scalar);
        let moved = relative_gap(
            &s.particles.rho[walls.clone()],
            &want.particles.rho[walls.clone()],
        );
        assert!(moved > 1e-4, "{name}: the mirror moved nothing ({moved:e})");
        for lanes in Lanes::on_this_cpu() {
            let got = run(lanes);
            let d = relative_gap(
                &want.particles.rho[walls.clone()],
                &got.particles.rho[walls.clone()],
            );
            assert!(
                d < 4e-6,
                "{name}, {lanes}: rho differs by {d:e} of its largest"
            );
        }
    }
}
