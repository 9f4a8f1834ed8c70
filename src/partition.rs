//! `sluice plan --ranks N`: how an MPI run would cut the domain, and what the cost
//! model says of it.

use sluice_engine::decompose::{self, Decomposition};
use sluice_engine::scene::Setup;

use crate::CliError;

pub fn print(setup: &Setup, ranks: usize) -> Result<(), CliError> {
    let state = &setup.state;
    let d = sluice_systems::link::decomposition(setup, ranks)
        .map_err(|e| CliError::Usage(format!("--ranks {ranks}: {e}")))?;
    println!("{}", table(&d, state.grid.cell, setup.rebalance));
    println!("{}", scaling(&d, state.params.dim, ranks));
    Ok(())
}

fn table(d: &Decomposition, cell: f32, rebalance: f32) -> String {
    let mut out = format!(
        "decomposition: {} slabs along {}, cut on cell planes of {:.4} m, halo {:.4} m, \
         balanced by load (a wall particle {:.2} of a fluid one); imbalance {:.1}% (cut again \
         past {:.0}%: run.rebalance), halo sent per step {} particles\n",
        d.slabs.len(),
        d.axis_name(),
        cell,
        d.halo_width,
        d.wall_cost,
        100.0 * d.imbalance(),
        100.0 * rebalance,
        d.halo_total(),
    );
    out += &format!(
        "{:<5} {:<13} {:<21} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "rank", "planes", "bounds (m)", "particles", "load", "halo low", "halo high", "efficiency"
    );
    for (r, s) in d.slabs.iter().enumerate() {
        out += &format!(
            "\n{:<5} {:<13} {:<21} {:>10} {:>10} {:>10} {:>10} {:>9.1}%",
            r,
            format!("{}..{}", s.planes.start, s.planes.end),
            format!("{:.4}..{:.4}", s.bounds.0, s.bounds.1),
            s.particles,
            s.load / decompose::FLUID_LOAD,
            s.halo.0,
            s.halo.1,
            100.0 * s.efficiency(),
        );
    }
    out
}

/// The model's verdict: this partition's speed-up, how far slabs go on this scene,
/// and what recursive bisection would give at the same rank count.
fn scaling(d: &Decomposition, dim: u32, ranks: usize) -> String {
    let length = d.extent[d.axis];
    let limit = decompose::slab_limit(length, d.halo_width);
    format!(
        "cost model: speed-up {:.2} over one rank (the busiest rank's load, a halo particle \
         {:.1} of a fluid one); up to {} slabs fit on this scene, each a halo wide; at {} \
         ranks slabs give {:.1}%, recursive bisection in {} axes {:.1}%",
        d.speedup(),
        decompose::HALO_COST,
        limit,
        ranks,
        100.0 * decompose::slab_efficiency(length, ranks, d.halo_width),
        if dim == 2 { 2 } else { 3 },
        100.0 * decompose::bisection_efficiency(d.extent, dim, ranks, d.halo_width),
    )
}
