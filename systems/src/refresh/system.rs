use std::sync::Arc;

use sluice_engine::gpu::GpuColumns;
use sluice_engine::{
    Field, PARTICLE_STATE, Particles, StepError, System, SystemInfo, View, declare, parcel,
};

use crate::link::Link;

/// What a refresh sends: the persistent columns but the ghost offset (which never
/// changes), the half-step state with the kind and id that tell the receiver it is the
/// particle it holds (`PARTICLE_STATE` lists them in that order).
const SENT: &[Field] = PARTICLE_STATE.split_at(8).0;

/// What a refresh overwrites: the half-step state.
const REFRESHED: &[Field] = SENT.split_at(6).0;

/// Refresh: Symplectic's second exchange, between `predict` and the half-step sweep.
/// Each rank sends its neighbours the half-step state of the particles it sent them as
/// halo at the start of the step, and overwrites its own halo with what they send. A
/// halo particle's own prediction used no rates (`interact` leaves the halo's zero);
/// its owner's is the one one process computes. The halo is
/// the same particles in the same places, so the neighbour list stays valid, as it
/// does for one process between the halves. The GPU twin packs and unpacks on the GPU:
/// only the halo crosses to the host.
pub struct Refresh {
    info: SystemInfo,
    link: Arc<Link>,
    gpu: Option<super::RefreshGpu>,
}

impl Refresh {
    pub fn new(link: Arc<Link>) -> Refresh {
        let info = declare!("refresh", Comm,
            reads [Order, Kind, Id],
            writes [Position, Velocity, VelocityPrev, Density, DensityPrev, Pressure], gpu);
        Refresh {
            info,
            link,
            gpu: None,
        }
    }

    /// The parcels a neighbour sent, each checked against the ids of the halo slots it
    /// refreshes (`ours`, in slot order).
    fn receive(
        &self,
        step: u64,
        sent: (Vec<u8>, Vec<u8>),
        ours: [Vec<u32>; 2],
    ) -> Result<[Particles; 2], StepError> {
        let fail = |message: String| StepError::Comm {
            step,
            rank: self.link.rank(),
            message,
        };
        let [low, high] = ours;
        let check = |bytes: Vec<u8>, ours: Vec<u32>| -> Result<Particles, StepError> {
            let p = parcel::from_bytes(&bytes)
                .map_err(|e| fail(format!("the half-step halo from a neighbour: {e}")))?;
            if p.len() != ours.len() {
                return Err(fail(format!(
                    "a neighbour refreshed {} halo particles, it had sent {}",
                    p.len(),
                    ours.len()
                )));
            }
            if let Some(k) = (0..p.len()).find(|&k| p.id[k] != ours[k]) {
                return Err(fail(format!(
                    "the refreshed halo particle {} is not the one sent ({})",
                    p.id[k], ours[k]
                )));
            }
            Ok(p)
        };
        Ok([check(sent.0, low)?, check(sent.1, high)?])
    }
}

impl System for Refresh {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let order = v.order.get();
        let mut at = vec![0usize; order.len()];
        for (i, &old) in order.iter().enumerate() {
            at[old as usize] = i;
        }
        let halo = self.link.halo();
        let pack = |sent: &[usize]| -> Vec<u8> {
            let which: Vec<usize> = sent.iter().map(|&old| at[old]).collect();
            let pick3 = |c: &[glam::Vec3]| which.iter().map(|&i| c[i]).collect();
            let pick = |c: &[f32]| which.iter().map(|&i| c[i]).collect();
            parcel::to_bytes(&Particles {
                pos: pick3(v.pos.get()),
                vel: pick3(v.vel.get()),
                vel_prev: pick3(v.vel_prev.get()),
                rho: pick(v.rho.get()),
                rho_prev: pick(v.rho_prev.get()),
                press: pick(v.press.get()),
                kind: which.iter().map(|&i| v.kind.get()[i]).collect(),
                id: which.iter().map(|&i| v.id.get()[i]).collect(),
                ..Particles::default()
            })
        };
        let (down, up) = (pack(&halo.sent.0), pack(&halo.sent.1));
        let sent = self.link.comm.swap(down, up);
        let slots = [halo.from_low, halo.from_high];
        let ours = slots
            .clone()
            .map(|s| s.map(|old| v.id.get()[at[old]]).collect());
        let came = self.receive(v.step, sent, ours)?;
        for (p, slots) in came.iter().zip(slots) {
            for (k, old) in slots.enumerate() {
                let i = at[old];
                v.pos.get_mut()[i] = p.pos[k];
                v.vel.get_mut()[i] = p.vel[k];
                v.vel_prev.get_mut()[i] = p.vel_prev[k];
                v.rho.get_mut()[i] = p.rho[k];
                v.rho_prev.get_mut()[i] = p.rho_prev[k];
                v.press.get_mut()[i] = p.press[k];
            }
        }
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let halo = self.link.halo();
        let (down, up) = (halo.sent.0.len(), halo.sent.1.len());
        let (low, high) = (halo.from_low.len(), halo.from_high.len());
        let lists: Vec<u32> = (halo.sent.0.iter().chain(&halo.sent.1).copied())
            .chain(halo.from_low.clone())
            .chain(halo.from_high.clone())
            .map(|i| i as u32)
            .collect();
        let twin = self
            .gpu
            .get_or_insert_with(|| super::RefreshGpu::new(&g.ctx));
        twin.begin(g, &lists, v.len);
        let ids: &[Field] = &[Field::Id];
        let words = twin.pack(
            g,
            &[
                ((0, down), SENT),
                ((down, up), SENT),
                ((down + up, low), ids),
                ((down + up + low, high), ids),
            ],
        );
        let mut at = 0;
        let mut take = |n: usize| {
            let piece = &words[at..at + n];
            at += n;
            piece
        };
        let mut parcel = |m: usize| {
            let mut p = Particles::default();
            for &f in SENT {
                p.set_bytes(f, bytemuck::cast_slice(take(m * f.words() as usize)));
            }
            parcel::to_bytes(&p)
        };
        let out = (parcel(down), parcel(up));
        let ours = [take(low).to_vec(), take(high).to_vec()];
        let sent = self.link.comm.swap(out.0, out.1);
        let came = self.receive(v.step, sent, ours)?;
        let twin = self.gpu.as_mut().expect("made above");
        let firsts = [down + up, down + up + low];
        for (p, first) in came.iter().zip(firsts) {
            let values: Vec<u32> = REFRESHED
                .iter()
                .flat_map(|&f| bytemuck::cast_slice::<u8, u32>(p.bytes(f)).iter().copied())
                .collect();
            twin.unpack(g, (first, p.len()), REFRESHED, &values);
        }
        Ok(())
    }
}
