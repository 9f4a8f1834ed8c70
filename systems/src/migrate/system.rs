use std::collections::HashSet;
use std::sync::Arc;

use sluice_engine::gpu::GpuColumns;
use sluice_engine::particles::Kind;
use sluice_engine::{Field, Particles, StepError, System, SystemInfo, View, declare};

use crate::link::{Link, adopt, give_back, hand_over, lend};
use crate::pick;

/// Migrate: at the end of a step, drops the halo `exchange` appended (and whatever the
/// step logged about it: its exclusions are its owner's to log), sends the particles
/// that crossed a cut to the rank that owns them now, with every column, and adopts
/// those its neighbours send. It also drops the particles a GPU reorder moved past the
/// live end (the last entry of `cell_begin`), which one process drops when its step
/// ends, and leaves that entry the new count: the cell table no longer describes the
/// particles, and the end of the step must not cut the ones that came in.
///
/// The GPU twin sorts the particles into those that stay and those that leave on the
/// GPU, compacts the columns there, downloads only the leavers and uploads only what
/// comes in.
pub struct Migrate {
    info: SystemInfo,
    link: Arc<Link>,
    columns: Vec<Field>,
    gpu: Option<super::MigrateGpu>,
}

impl Migrate {
    /// `columns`: every particle column of the run (`link::columns`).
    pub fn new(link: Arc<Link>, columns: &[Field]) -> Migrate {
        let info = declare!("migrate", Comm, reads[Order, CellBegin],
            writes[Exclusions, CellBegin], gpu)
        .writes(columns);
        Migrate {
            info,
            link,
            columns: columns.to_vec(),
            gpu: None,
        }
    }

    /// Forgets what this step logged about the halo (`exchange` left its ids).
    fn forget_halo(&self, v: &mut View) {
        let step = v.step;
        if !v.exclusions.get().iter().any(|e| e.step == step) {
            return;
        }
        let halo: HashSet<u32> = self.link.halo().ids.into_iter().collect();
        v.exclusions
            .get_mut()
            .retain(|e| e.step != step || !halo.contains(&e.id));
    }
}

/// The index of the live end in `cell_begin`: its last entry.
fn live_end(v: &View) -> usize {
    2 * v.grid.ncells() as usize
}

impl System for Migrate {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let rank = self.link.rank();
        let step = v.step;
        let order = v.order.get().clone();
        let end = live_end(v);
        let live = v.cell_begin.get().get(end).map_or(v.len, |&n| n as usize);
        let mut p = lend(v);
        let keep: Vec<bool> = (0..p.len())
            .map(|i| i < live && !self.link.is_halo(order[i]))
            .collect();
        self.forget_halo(v);
        let mine: Vec<usize> = (0..p.len())
            .filter(|&i| keep[i] && p.kind[i] != Kind::EXCLUDED)
            .collect();
        let pos: Vec<_> = mine.iter().map(|&i| p.pos[i]).collect();
        let leavers = self.link.cut().leavers(rank, &pos);
        let what = "the particles a neighbour sent";
        hand_over(&self.link, &mut p, keep, &mine, leavers, (step, what))?;
        let n = p.len() as u32;
        give_back(v, p);
        if let Some(last) = v.cell_begin.get_mut().get_mut(end) {
            *last = n;
        }
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let (rank, step, n) = (self.link.rank(), v.step, v.len);
        let owned = self.link.owned();
        self.forget_halo(v);
        let twin = self
            .gpu
            .get_or_insert_with(|| super::MigrateGpu::new(&g.ctx));
        let slab = super::Slab::of(&self.link.cut(), rank, owned);
        twin.slab.set(&g.ctx, 0, &slab);
        let [kept, down, up] = twin.picker.sort(g, n, twin.slab.binding(0));
        let persistent = pick::persistent(&self.columns);
        let mut out = twin.picker.parcels(g, &[(1, down), (2, up)], &persistent);
        twin.picker.compact(g, (0, kept), &self.columns);
        let (up, down) = (out.pop(), out.pop());
        let to_bytes = |p: Option<(Particles, Vec<usize>)>| {
            sluice_engine::parcel::to_bytes(&p.unwrap_or_default().0)
        };
        let sent = self.link.comm.swap(to_bytes(down), to_bytes(up));
        let mut came = Particles::default();
        adopt(
            &mut came,
            sent,
            step,
            rank,
            "the particles a neighbour sent",
        )?;
        pick::append(g, kept, &came, &self.columns);
        let end = kept + came.len();
        let mut p = lend(v);
        p.resize(&self.columns, end);
        give_back(v, p);
        let at = live_end(v);
        g.write_from(Field::CellBegin, at, bytemuck::bytes_of(&(end as u32)));
        if let Some(last) = v.cell_begin.get_mut().get_mut(at) {
            *last = end as u32;
        }
        Ok(())
    }
}
