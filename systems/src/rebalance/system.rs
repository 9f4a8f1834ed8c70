use std::sync::Arc;

use sluice_engine::particles::Kind;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

use crate::link::{Link, give_back, hand_over, lend};

/// Steps between the checks of the balance: each is one reduction of a count per rank,
/// cheap beside a step, and the load drifts over hundreds of steps, not one.
pub const CHECK_EVERY: u64 = 20;

/// Rebalance: at the end of a step (after `migrate`), every `CHECK_EVERY` steps, finds
/// how many particles each rank holds; where the busiest holds more than the scene's
/// `run.rebalance` over the mean, cuts the domain again from the particles per cell
/// plane over all ranks (`Decomposition::recut`), and hands each particle to its new
/// owner. A slab can move by more than a neighbour's width, so the hand-over repeats,
/// one neighbour further each time, until no rank holds a particle it does not own.
/// The cut changes nothing of the results: a rank meets every neighbour of its
/// particles in the order one process does, whatever the partition.
pub struct Rebalance {
    info: SystemInfo,
    link: Arc<Link>,
}

impl Rebalance {
    /// `columns`: every particle column of the run (`link::columns`).
    pub fn new(link: Arc<Link>, columns: &[Field]) -> Rebalance {
        let info = declare!("rebalance", Comm).writes(columns);
        Rebalance { info, link }
    }
}

impl System for Rebalance {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        if !v.step.is_multiple_of(CHECK_EVERY) {
            return Ok(());
        }
        let (rank, ranks) = (self.link.rank(), self.link.comm.size());
        let mut p = lend(v);
        let live = |p: &sluice_engine::Particles| -> Vec<usize> {
            (0..p.len())
                .filter(|&i| p.kind[i] != Kind::EXCLUDED)
                .collect()
        };
        let mut held = vec![0u64; ranks];
        held[rank] = live(&p).len() as u64;
        self.link.comm.sum_u64s(&mut held);
        let counts = held.iter().map(|&c| c as usize);
        if !sluice_engine::decompose::needs_rebalance(counts, self.link.rebalance) {
            give_back(v, p);
            return Ok(());
        }
        let mine: Vec<_> = live(&p).iter().map(|&i| p.pos[i]).collect();
        let mut planes = self.link.cut().plane_counts(v.grid, &mine);
        self.link.comm.sum_u64s(&mut planes);
        // Too few planes for the ranks now (all the particles in a corner): keep the
        // cut, which still holds every particle.
        let recut = self.link.cut().recut(v.grid, &planes);
        if let Ok(d) = recut {
            self.link.recut(d);
            loop {
                let mine = live(&p);
                let pos: Vec<_> = mine.iter().map(|&i| p.pos[i]).collect();
                let leavers = self.link.cut().leavers(rank, &pos);
                let moving = (leavers.0.len() + leavers.1.len()) as u64;
                if self.link.comm.sum_u64(moving) == 0 {
                    break;
                }
                let keep = vec![true; p.len()];
                let what = (v.step, "the particles of a new cut");
                hand_over(&self.link, &mut p, keep, &mine, leavers, what)?;
            }
        }
        give_back(v, p);
        Ok(())
    }
}
