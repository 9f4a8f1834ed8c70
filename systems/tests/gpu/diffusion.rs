//! Density diffusion in `interact` agrees on both backends, variant by variant, and
//! takes the pairs its variant names: the term alone (the density rate with it less the
//! rate without it, on each backend) is compared, since it is a small part of the rate.

use sluice_engine::scene::DiffusionKind;
use sluice_engine::{Backend, Kind, SimState};
use sluice_systems::interact::{DiffusionRule, Interact};

use crate::common::{DAM_2D, DAM_3D, gpu, moving_state, one_stage, relative_gap};

/// The density rates of the fluid particles after `interact` alone on `backend`.
fn drho(s: &SimState, rule: Option<DiffusionRule>, backend: Backend) -> Vec<f32> {
    let ctx = match backend {
        Backend::Cpu => None,
        Backend::Gpu => Some(gpu("diffusion_agrees_on_cpu_and_gpu").expect("an adapter")),
    };
    let system = Interact::new(true).with_diffusion(rule);
    let out = one_stage(system, backend, s, ctx).unwrap();
    out.particles.drho[s.fluid_range()].to_vec()
}

/// Whether each fluid particle has a boundary particle within 2h.
fn near_walls(s: &SimState) -> Vec<bool> {
    let p = &s.particles;
    let reach2 = 4.0 * s.params.h * s.params.h;
    let walls: Vec<_> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::BOUNDARY)
        .collect();
    s.fluid_range()
        .map(|a| {
            walls
                .iter()
                .any(|&b| (p.pos[a] - p.pos[b]).length_squared() < reach2)
        })
        .collect()
}

#[test]
fn diffusion_agrees_on_cpu_and_gpu() {
    if gpu("diffusion_agrees_on_cpu_and_gpu").is_none() {
        return;
    }
    let rules = [
        ("MolteniColagrossi", DiffusionKind::MolteniColagrossi, false),
        (
            "MolteniColagrossi, mDBC",
            DiffusionKind::MolteniColagrossi,
            true,
        ),
        ("Fourtakas", DiffusionKind::Fourtakas, false),
        ("FourtakasFull", DiffusionKind::FourtakasFull, false),
    ];
    for (scene, text, steps) in [("2D", DAM_2D, 300), ("3D", DAM_3D, 100)] {
        let mut s = moving_state(text, steps);
        // Delta 0.1 as DualSPHysics' examples; Fourtakas' hydrostatic factor for all, so
        // that each variant's own switch decides whether it is used.
        s.params = s.params.with_density_diffusion(0.1, true);
        let near = near_walls(&s);
        assert!(near.iter().any(|&x| x) && near.iter().any(|&x| !x));
        let backends = [Backend::Cpu, Backend::Gpu];
        let plain = backends.map(|b| drho(&s, None, b));
        for (name, kind, modified) in rules {
            let rule = DiffusionRule::of(kind, modified);
            let what = format!("{scene}, {name}");
            let term: Vec<Vec<f32>> = backends
                .iter()
                .zip(&plain)
                .map(|(&b, plain)| {
                    let with = drho(&s, Some(rule), b);
                    with.iter().zip(plain).map(|(w, p)| w - p).collect()
                })
                .collect();
            let [cpu, gpu] = [&term[0], &term[1]];
            let largest = cpu.iter().fold(0f32, |m, x| m.max(x.abs()));
            let rate = plain[0].iter().fold(0f32, |m, x| m.max(x.abs()));
            // The term is there, and is more than the rounding of the rate it is added to.
            assert!(
                largest > 1e-3 * rate,
                "{what}: |D| <= {largest}, |drho| {rate}"
            );
            let gap = relative_gap(cpu, gpu);
            assert!(
                gap < 2e-3,
                "{what}: D differs by {gap:e} of its largest value"
            );
            for (i, &near) in near.iter().enumerate() {
                // A particle the rule leaves without diffusion has the 2011 rate exactly.
                if near && rule.none_near_walls {
                    assert_eq!(cpu[i], 0.0, "{what}: CPU diffuses fluid particle {i}");
                    assert_eq!(gpu[i], 0.0, "{what}: GPU diffuses fluid particle {i}");
                }
            }
            // Particles near walls do get a term where the rule gives them one.
            if !rule.none_near_walls {
                let diffused = near.iter().zip(cpu).filter(|(n, d)| **n && **d != 0.0);
                assert!(
                    diffused.count() > 0,
                    "{what}: no particle near a wall diffused"
                );
            }
        }
    }
}
