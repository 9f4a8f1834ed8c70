use std::sync::Arc;

use sluice_engine::gpu::GpuColumns;
use sluice_engine::{
    Field, PARTICLE_STATE, Schedule, StepError, System, SystemInfo, View, declare,
};

use crate::link::Link;

/// What Symplectic's refresh overwrites: the half-step state, the first six columns of
/// `PARTICLE_STATE` (the kind, the id and the ghost offset do not change in a step).
const HALF_STEP: &[Field] = PARTICLE_STATE.split_at(6).0;

/// What a refresh after `mirror` or `filter` overwrites: the densities they rewrite,
/// with the pressures that follow from them.
const DENSITY: &[Field] = &[Field::Density, Field::Pressure];

/// Refresh: overwrites this rank's halo with what its owners hold now. Each rank sends
/// its neighbours the columns `refreshed` of the particles it sent them as halo at the
/// start of the step (with their ids, which the receiver checks against the particles
/// it holds), and overwrites its own halo with what they send. The halo is the same
/// particles in the same places, so the neighbour list stays valid.
///
/// - Symplectic's second exchange, between `predict` and the half-step sweep: a halo
///   particle's own prediction used no rates (`interact` leaves the halo's zero); its
///   owner's is the one one process computes.
/// - After `mirror` and after `filter` (on its steps): each rewrites a particle's
///   density from its neighbours, which the halo's outer particles lack, so their
///   values come from their owners instead. The halo then need only reach the kernel
///   support past the cut (plus mDBC's ghost offset), not twice it.
///
/// The GPU twin packs and unpacks on the GPU: only the halo crosses to the host.
pub struct Refresh {
    info: SystemInfo,
    link: Arc<Link>,
    refreshed: &'static [Field],
    schedule: Schedule,
    phase: Phase,
    gpu: Option<super::RefreshGpu>,
}

/// What a refresh system does of the exchange: all of it, or one half of a refresh
/// split around the interior's interaction (`Refresh::split`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Sends and waits for the neighbours' messages.
    Whole,
    /// Packs and posts the messages, and returns without waiting (`Comm::post`).
    Post,
    /// Waits for what the neighbours posted and overwrites the halo with it.
    Land,
}

impl Refresh {
    /// Symplectic's refresh of the half-step state.
    pub fn half_step(link: Arc<Link>) -> Refresh {
        Refresh::of(link, HALF_STEP, Schedule::EveryStep)
    }

    /// The refresh of the densities a system before it rewrote, on that system's
    /// steps.
    pub fn density(link: Arc<Link>, schedule: Schedule) -> Refresh {
        Refresh::of(link, DENSITY, schedule)
    }

    fn of(link: Arc<Link>, refreshed: &'static [Field], schedule: Schedule) -> Refresh {
        let info = declare!("refresh", Comm, reads [Order, Id], gpu).writes(refreshed);
        Refresh {
            info,
            link,
            refreshed,
            schedule,
            phase: Phase::Whole,
            gpu: None,
        }
    }

    /// The two halves of this refresh, to run with the interior's interaction between
    /// them: the first posts the messages, the second waits for them and overwrites the
    /// halo, on the same steps. The first only reads the columns; the second writes
    /// them, where the whole refresh stood for the systems after it.
    pub fn split(self) -> (Refresh, Refresh) {
        let post = Refresh {
            info: declare!("refresh", Comm, reads [Order, Id], gpu).reads(self.refreshed),
            phase: Phase::Post,
            gpu: None,
            link: self.link.clone(),
            ..self
        };
        let land = Refresh {
            phase: Phase::Land,
            ..self
        };
        (post, land)
    }

    /// The columns of a message, field by field: the refreshed ones, then the ids.
    fn sent(&self) -> Vec<Field> {
        [self.refreshed, &[Field::Id]].concat()
    }

    /// Words a particle takes in a message.
    fn words(&self) -> usize {
        self.sent().iter().map(|f| f.words() as usize).sum()
    }

    /// Of each message a neighbour sent (field by field: the refreshed columns, then
    /// the ids), the refreshed columns' words, checked against the ids of the halo
    /// slots it refreshes (`ours`, in slot order).
    fn receive(
        &self,
        step: u64,
        sent: (Vec<u8>, Vec<u8>),
        ours: [Vec<u32>; 2],
    ) -> Result<[Vec<u32>; 2], StepError> {
        let fail = |message: String| StepError::Comm {
            step,
            rank: self.link.rank(),
            message,
        };
        let [low, high] = ours;
        let check = |bytes: Vec<u8>, ours: Vec<u32>| -> Result<Vec<u32>, StepError> {
            let m = ours.len();
            if bytes.len() != 4 * m * self.words() {
                return Err(fail(format!(
                    "a neighbour refreshed {} bytes of halo, {m} particles of {} words \
                     were sent",
                    bytes.len(),
                    self.words()
                )));
            }
            let mut words: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes);
            let ids = words.split_off(words.len() - m);
            if let Some(k) = (0..m).find(|&k| ids[k] != ours[k]) {
                return Err(fail(format!(
                    "the refreshed halo particle {} is not the one sent ({})",
                    ids[k], ours[k]
                )));
            }
            Ok(words)
        };
        Ok([check(sent.0, low)?, check(sent.1, high)?])
    }
}

/// The bytes of column `f` of the view, one of the fields a refresh sends.
fn bytes<'a>(v: &'a View, f: Field) -> &'a [u8] {
    v.column_bytes(f)
        .unwrap_or_else(|| unreachable!("`{f}` is not a particle column"))
}

/// The bytes of column `f` of the view, one of the fields a refresh overwrites.
fn bytes_mut<'a>(v: &'a mut View, f: Field) -> &'a mut [u8] {
    v.column_mut(f)
        .unwrap_or_else(|| unreachable!("`{f}` is not a particle column"))
        .into_bytes()
}

impl System for Refresh {
    sluice_engine::declared!(field info);

    fn schedule(&self) -> Schedule {
        self.schedule
    }

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let order = v.order.get();
        let mut at = vec![0usize; order.len()];
        for (i, &old) in order.iter().enumerate() {
            at[old as usize] = i;
        }
        let halo = self.link.halo();
        let sent = self.sent();
        let pack = |list: &[usize]| -> Vec<u8> {
            let mut out = Vec::with_capacity(4 * list.len() * self.words());
            for &f in &sent {
                let (column, w) = (bytes(v, f), 4 * f.words() as usize);
                for &old in list {
                    let i = at[old];
                    out.extend_from_slice(&column[i * w..(i + 1) * w]);
                }
            }
            out
        };
        let comm = &self.link.comm;
        let came = match self.phase {
            Phase::Whole => comm.swap(pack(&halo.sent.0), pack(&halo.sent.1)),
            Phase::Post => {
                comm.post(pack(&halo.sent.0), pack(&halo.sent.1));
                return Ok(());
            }
            Phase::Land => comm.collect(),
        };
        let slots = [halo.from_low, halo.from_high];
        let ours = slots
            .clone()
            .map(|s| s.map(|old| v.id.get()[at[old]]).collect());
        let came = self.receive(v.step, came, ours)?;
        for (words, slots) in came.iter().zip(slots) {
            let m = slots.len();
            let mut from: &[u8] = bytemuck::cast_slice(words);
            for &f in self.refreshed {
                let w = 4 * f.words() as usize;
                let column = bytes_mut(v, f);
                for (k, old) in slots.clone().enumerate() {
                    let i = at[old];
                    column[i * w..(i + 1) * w].copy_from_slice(&from[k * w..(k + 1) * w]);
                }
                from = &from[m * w..];
            }
        }
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let halo = self.link.halo();
        let (down, up) = (halo.sent.0.len(), halo.sent.1.len());
        let low = halo.from_low.len();
        let lists: Vec<u32> = (halo.sent.0.iter().chain(&halo.sent.1).copied())
            .chain(halo.from_low.clone())
            .chain(halo.from_high.clone())
            .map(|i| i as u32)
            .collect();
        let sent = self.sent();
        let twin = self
            .gpu
            .get_or_insert_with(|| super::RefreshGpu::new(&g.ctx));
        twin.begin(g, &lists, v.len);
        let comm = &self.link.comm;
        let came = match self.phase {
            Phase::Land => comm.collect(),
            Phase::Whole | Phase::Post => {
                let words = twin.pack(g, &[((0, down), &sent), ((down, up), &sent)]);
                let (out_down, out_up) = words.split_at(down * self.words());
                let bytes = |w: &[u32]| bytemuck::cast_slice::<u32, u8>(w).to_vec();
                let (out_down, out_up) = (bytes(out_down), bytes(out_up));
                if self.phase == Phase::Post {
                    comm.post(out_down, out_up);
                    return Ok(());
                }
                comm.swap(out_down, out_up)
            }
        };
        // The ids `exchange` appended, in slot order: the particles each slot holds.
        let (ours_low, ours_high) = halo.ids.split_at(low);
        let came = self.receive(v.step, came, [ours_low.to_vec(), ours_high.to_vec()])?;
        let twin = self.gpu.as_mut().expect("made above");
        let firsts = [down + up, down + up + low];
        for ((values, first), m) in came.iter().zip(firsts).zip([low, halo.from_high.len()]) {
            twin.unpack(g, (first, m), self.refreshed, values);
        }
        Ok(())
    }
}
