use std::sync::Arc;

use sluice_engine::gpu::GpuColumns;
use sluice_engine::particles::Kind;
use sluice_engine::{
    Field, Grid, Particles, Schedule, StepError, System, SystemInfo, View, declare,
};

use crate::link::{Link, give_back, hand_over, lend};

/// Steps between the checks of the balance: each is one reduction of a count per rank,
/// cheap beside a step, and the load drifts over hundreds of steps, not one.
pub const CHECK_EVERY: u32 = 20;

/// Rebalance: at the end of a step (after `migrate`), every `CHECK_EVERY` steps, finds
/// the load each rank carries (its particles weighed by kind, `Decomposition::load`);
/// where the busiest carries more than the scene's `run.rebalance` over the mean, cuts
/// the domain again from the particles and loads per cell plane over all ranks
/// (`Decomposition::recut`), and hands each particle to its new owner. A slab can move
/// by more than a neighbour's width, so the hand-over repeats, one neighbour further
/// each time, until no rank holds a particle it does not own.
/// The cut changes nothing of the results: a rank meets every neighbour of its
/// particles in the order one process does, whatever the partition. Between its
/// checks it is not due, so a GPU rank's columns stay on the GPU. Like `migrate`, it
/// leaves the last entry of `cell_begin` the new count, so that the end of the step
/// keeps the particles that came in.
pub struct Rebalance {
    info: SystemInfo,
    link: Arc<Link>,
    columns: Vec<Field>,
}

impl Rebalance {
    /// `columns`: every particle column of the run (`link::columns`).
    pub fn new(link: Arc<Link>, columns: &[Field]) -> Rebalance {
        let info = declare!("rebalance", Comm, writes[CellBegin], gpu).writes(columns);
        Rebalance {
            info,
            link,
            columns: columns.to_vec(),
        }
    }
}

impl Rebalance {
    /// Whether the ranks, carrying `load` here, should be cut again: every rank asks
    /// at the same step.
    fn due(&self, load: u64) -> bool {
        let (rank, ranks) = (self.link.rank(), self.link.comm.size());
        let mut loads = vec![0u64; ranks];
        loads[rank] = load;
        self.link.comm.sum_u64s(&mut loads);
        sluice_engine::decompose::needs_rebalance(loads.into_iter(), self.link.rebalance)
    }

    /// This rank's load, from its kinds: the particles this step excluded weigh
    /// nothing.
    fn load(&self, kind: &[Kind]) -> u64 {
        let cut = self.link.cut();
        kind.iter().map(|&k| cut.load(k)).sum()
    }

    /// Cuts the domain again from the live particles over all ranks and hands `p`'s
    /// to their new owners.
    fn recut(&self, grid: &Grid, step: u64, p: &mut Particles) -> Result<(), StepError> {
        let rank = self.link.rank();
        let live = |p: &Particles| -> Vec<usize> {
            (0..p.len())
                .filter(|&i| p.kind[i] != Kind::EXCLUDED)
                .collect()
        };
        let (pos, kind): (Vec<_>, Vec<_>) = live(p).iter().map(|&i| (p.pos[i], p.kind[i])).unzip();
        let mut planes = self.link.cut().planes(grid, (&pos, &kind)).to_words();
        self.link.comm.sum_u64s(&mut planes);
        let planes = sluice_engine::decompose::Planes::from_words(&planes);
        // Too few planes for the ranks now (all the particles in a corner): keep the
        // cut, which still holds every particle.
        let Ok(d) = self.link.cut().recut(grid, &planes) else {
            return Ok(());
        };
        self.link.recut(d);
        loop {
            let mine = live(p);
            let pos: Vec<_> = mine.iter().map(|&i| p.pos[i]).collect();
            let leavers = self.link.cut().leavers(rank, &pos);
            let moving = (leavers.0.len() + leavers.1.len()) as u64;
            if self.link.comm.sum_u64(moving) == 0 {
                return Ok(());
            }
            let keep = vec![true; p.len()];
            let what = (step, "the particles of a new cut");
            hand_over(&self.link, p, keep, &mine, leavers, what)?;
        }
    }
}

impl System for Rebalance {
    sluice_engine::declared!(field info);

    fn schedule(&self) -> Schedule {
        Schedule::Every(CHECK_EVERY)
    }

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        if !self.due(self.load(&v.kind.get()[..v.len])) {
            return Ok(());
        }
        let mut p = lend(v);
        let recut = self.recut(v.grid, v.step, &mut p);
        let n = p.len() as u32;
        give_back(v, p);
        let end = 2 * v.grid.ncells() as usize;
        if let Some(last) = v.cell_begin.get_mut().get_mut(end) {
            *last = n;
        }
        recut
    }

    /// A check reads the kinds (4 bytes a particle, every `CHECK_EVERY` steps); only a
    /// new cut takes the columns through the host (whole: any particle may change
    /// hands), and back.
    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kind: Vec<Kind> = bytemuck::pod_collect_to_vec(&g.download(Field::Kind, v.len));
        if !self.due(self.load(&kind)) {
            return Ok(());
        }
        let mut p = lend(v);
        for &f in &self.columns {
            p.set_bytes(f, &g.download(f, v.len));
        }
        let recut = self.recut(v.grid, v.step, &mut p);
        for &f in &self.columns {
            g.upload(f, p.bytes(f));
        }
        let (n, end) = (p.len() as u32, 2 * v.grid.ncells() as usize);
        give_back(v, p);
        g.write_from(Field::CellBegin, end, bytemuck::bytes_of(&n));
        recut
    }
}
