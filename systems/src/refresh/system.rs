use std::sync::Arc;

use sluice_engine::{Particles, StepError, System, SystemInfo, View, declare, parcel};

use crate::link::Link;

/// Refresh: Symplectic's second exchange, between `predict` and the half-step sweep.
/// Each rank sends its neighbours the half-step state of the particles it sent them as
/// halo at the start of the step, and overwrites its own halo with what they send. A
/// halo particle's own prediction used no rates (`interact` leaves the halo's zero);
/// its owner's is the one one process computes. The halo is
/// the same particles in the same places, so the neighbour list stays valid, as it
/// does for one process between the halves.
pub struct Refresh {
    info: SystemInfo,
    link: Arc<Link>,
}

impl Refresh {
    pub fn new(link: Arc<Link>) -> Refresh {
        let info = declare!("refresh", Comm,
            reads [Order, Kind, Id],
            writes [Position, Velocity, VelocityPrev, Density, DensityPrev, Pressure]);
        Refresh { info, link }
    }
}

impl System for Refresh {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let (rank, step) = (self.link.rank(), v.step);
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
        let (from_low, from_high) = self.link.comm.swap(down, up);
        let fail = |message: String| StepError::Comm {
            step,
            rank,
            message,
        };
        for (bytes, slots) in [(from_low, halo.from_low), (from_high, halo.from_high)] {
            let p = parcel::from_bytes(&bytes)
                .map_err(|e| fail(format!("the half-step halo from a neighbour: {e}")))?;
            if p.len() != slots.len() {
                return Err(fail(format!(
                    "a neighbour refreshed {} halo particles, it had sent {}",
                    p.len(),
                    slots.len()
                )));
            }
            for (k, old) in slots.enumerate() {
                let i = at[old];
                if v.id.get()[i] != p.id[k] {
                    return Err(fail(format!(
                        "the refreshed halo particle {} is not the one sent ({})",
                        p.id[k],
                        v.id.get()[i]
                    )));
                }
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
}
