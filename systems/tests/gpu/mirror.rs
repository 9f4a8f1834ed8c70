//! `mirror` (mDBC) gives the boundary the same densities and pressures on both backends,
//! each run as a one-stage pipeline.

use sluice_engine::{Backend, Kind, Lanes, SimState, run_alone};
use sluice_systems::mirror::Mirror;
use sluice_systems::{bin::Bin, reorder::Reorder, sort::Sort};

use crate::common::{DAM_2D, DAM_3D, assembled, gpu, moved, one_stage, relative_gap, setup};

/// A scene text with mDBC.
fn modified(text: &str) -> String {
    text.replace(
        "run: (end_time",
        "physics: (boundary: Modified), run: (end_time",
    )
}

/// A scene's state after `steps` CPU steps with mDBC, its neighbour list rebuilt (the
/// ghost offsets permuted with the rest).
pub fn modified_state(text: &str, steps: usize) -> SimState {
    let sim = assembled(&modified(text));
    assert!(sim.pipeline.contains("mirror"));
    moved(sim, steps)
}

/// On a moving 2D and 3D dam break (tank walls, floor, their edges and corners, and a
/// solid box in 3D) the GPU's boundary densities are the CPU's within 2e-6 of the
/// largest (a few ulp of 1000 kg/m^3: both sum the same terms in the same order and
/// eliminate the same way, WGSL's division and square root not being correctly rounded),
/// and the pressures follow within 2e-4 of the largest (the EOS's x^7 of a density 2e-6
/// off moves it by 7 rho0 B 2e-6 / P_max). From walls reset to rho0, the mirror moves
/// densities by far more than that, sets the density rate of every wall particle with a
/// ghost to 0 (`confine` is not in the pipeline), and leaves the fluid's alone on both.
#[test]
fn mirror_agrees_on_cpu_and_gpu() {
    let (rho_bound, press_bound) = (2e-6, 2e-4);
    for (name, text, steps) in [("2D", DAM_2D, 200), ("3D", DAM_3D, 60)] {
        let mut s = modified_state(text, steps);
        let sentinel = -1234.5f32;
        s.particles.drho.fill(sentinel);
        for i in 0..s.particles.len() {
            if s.particles.kind[i] == Kind::BOUNDARY {
                s.particles.rho[i] = s.params.rho0;
            }
        }
        let Some(ctx) = gpu("mirror_agrees_on_cpu_and_gpu") else {
            return;
        };
        // The scalar loop, whose order of the sums the GPU's is (`lanes.rs` bounds the
        // vector loops against it).
        s.lanes = Lanes::Scalar;
        let cpu = one_stage(Mirror::default(), Backend::Cpu, &s, None).unwrap();
        let gpu = one_stage(Mirror::default(), Backend::Gpu, &s, Some(ctx)).unwrap();
        let boundary: Vec<usize> = (0..s.particles.len())
            .filter(|&i| s.particles.kind[i] == Kind::BOUNDARY)
            .collect();
        let pick = |v: &[f32]| boundary.iter().map(|&i| v[i]).collect::<Vec<f32>>();
        let (c, g) = (&cpu.particles, &gpu.particles);
        let shift: Vec<f32> = boundary
            .iter()
            .map(|&i| c.rho[i] - s.particles.rho[i])
            .collect();
        let moved = shift.iter().fold(0f32, |m, x| m.max(x.abs())) / s.params.rho0;
        assert!(
            moved > 100.0 * rho_bound,
            "{name}: the mirror moves densities by only {moved:e} of rho0"
        );
        let rho_gap = relative_gap(&pick(&c.rho), &pick(&g.rho));
        let press_gap = relative_gap(&pick(&c.press), &pick(&g.press));
        println!(
            "{name}: {} boundary, moved {moved:e}, rho gap {rho_gap:e}, press gap {press_gap:e}",
            boundary.len()
        );
        assert!(
            rho_gap <= rho_bound,
            "{name}: densities apart by {rho_gap:e}"
        );
        assert!(
            press_gap <= press_bound,
            "{name}: pressures apart by {press_gap:e}"
        );
        for (side, p) in [("cpu", c), ("gpu", g)] {
            for i in 0..p.len() {
                let ghosted =
                    p.kind[i] == Kind::BOUNDARY && s.particles.ghost[i] != glam::Vec3::ZERO;
                let expected = if ghosted { 0.0 } else { sentinel };
                assert_eq!(p.drho[i], expected, "{name}: {side} drho of particle {i}");
            }
        }
        for i in 0..s.particles.len() {
            if s.particles.kind[i] == Kind::FLUID {
                assert_eq!(
                    c.rho[i].to_bits(),
                    s.particles.rho[i].to_bits(),
                    "{name}: CPU fluid {i}"
                );
                assert_eq!(
                    g.rho[i].to_bits(),
                    s.particles.rho[i].to_bits(),
                    "{name}: GPU fluid {i}"
                );
                assert_eq!(
                    g.press[i].to_bits(),
                    s.particles.press[i].to_bits(),
                    "{name}: GPU fluid {i}"
                );
            }
        }
    }
}

/// `reorder` with mDBC permutes the ghost offsets the same way on both backends: on a
/// scene fresh from the build, whose first sort moves the wall particles from the build's
/// order into their cells' order.
#[test]
fn reorder_carries_the_ghost_offsets_on_cpu_and_gpu() {
    let mut s = setup(&modified(DAM_3D)).state;
    run_alone(&mut Bin::default(), &mut s).unwrap();
    run_alone(&mut Sort::default(), &mut s).unwrap();
    // The cell table of the order the reorder makes: the executor reads the live count
    // from it.
    let sorted: Vec<u32> = s
        .order
        .iter()
        .map(|&o| s.particles.key[o as usize])
        .collect();
    sluice_systems::tabulate::tabulate(&sorted, &mut s.cell_begin);
    let Some(ctx) = gpu("reorder_carries_the_ghost_offsets_on_cpu_and_gpu") else {
        return;
    };
    let cpu = one_stage(Reorder::new(true), Backend::Cpu, &s, None).unwrap();
    let gpu = one_stage(Reorder::new(true), Backend::Gpu, &s, Some(ctx)).unwrap();
    assert_ne!(cpu.particles.ghost, s.particles.ghost, "nothing moved");
    assert_eq!(cpu.particles.ghost, gpu.particles.ghost);
    for (i, &o) in s.order.iter().enumerate() {
        assert_eq!(cpu.particles.ghost[i], s.particles.ghost[o as usize]);
    }
}
