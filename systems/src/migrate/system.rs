use std::collections::HashSet;
use std::sync::Arc;

use sluice_engine::particles::Kind;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

use crate::link::{Link, give_back, hand_over, lend};

/// Migrate: at the end of a step, drops the halo `exchange` appended (and whatever the
/// step logged about it: its exclusions are its owner's to log), sends the particles
/// that crossed a cut to the rank that owns them now, with every column, and adopts
/// those its neighbours send.
pub struct Migrate {
    info: SystemInfo,
    link: Arc<Link>,
}

impl Migrate {
    /// `columns`: every particle column of the run (`link::columns`).
    pub fn new(link: Arc<Link>, columns: &[Field]) -> Migrate {
        let info = declare!("migrate", Comm, reads[Order], writes[Exclusions]).writes(columns);
        Migrate { info, link }
    }
}

impl System for Migrate {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let rank = self.link.rank();
        let step = v.step;
        let order = v.order.get().clone();
        let mut p = lend(v);
        let keep: Vec<bool> = (0..p.len()).map(|i| !self.link.is_halo(order[i])).collect();
        let halo: HashSet<u32> = (0..p.len())
            .filter(|&i| !keep[i])
            .map(|i| p.id[i])
            .collect();
        v.exclusions
            .get_mut()
            .retain(|e| e.step != step || !halo.contains(&e.id));
        let mine: Vec<usize> = (0..p.len())
            .filter(|&i| keep[i] && p.kind[i] != Kind::EXCLUDED)
            .collect();
        let pos: Vec<_> = mine.iter().map(|&i| p.pos[i]).collect();
        let leavers = self.link.cut().leavers(rank, &pos);
        let what = "the particles a neighbour sent";
        hand_over(&self.link, &mut p, keep, &mine, leavers, (step, what))?;
        give_back(v, p);
        Ok(())
    }
}
