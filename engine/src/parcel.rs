//! A parcel: some particles' persistent columns, taken out of one store to be added to
//! another. A rank sends one to each neighbour every step (its particles within the
//! halo of the cut, which the neighbour appends as its halo) and another with the
//! particles that crossed the cut (which the neighbour adopts). As bytes, so that any
//! transport carries it (`comm::Comm::swap`).

use glam::Vec3;

use crate::particles::{Kind, Particles};

/// The persistent columns of some particles, in the order they were taken.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Parcel {
    pub pos: Vec<Vec3>,
    pub vel: Vec<Vec3>,
    pub vel_prev: Vec<Vec3>,
    pub rho: Vec<f32>,
    pub rho_prev: Vec<f32>,
    pub press: Vec<f32>,
    pub kind: Vec<Kind>,
    pub id: Vec<u32>,
    /// Empty unless the store has ghost offsets (mDBC).
    pub ghost: Vec<Vec3>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a parcel of {len} bytes is cut short: {needed} bytes needed for {what}")]
pub struct ParcelError {
    pub len: usize,
    pub needed: usize,
    pub what: &'static str,
}

impl Parcel {
    /// Copies the particles at `which` (indices into `p`).
    pub fn take(p: &Particles, which: &[usize]) -> Parcel {
        fn pick<T: Copy>(column: &[T], which: &[usize]) -> Vec<T> {
            which.iter().map(|&i| column[i]).collect()
        }
        Parcel {
            pos: pick(&p.pos, which),
            vel: pick(&p.vel, which),
            vel_prev: pick(&p.vel_prev, which),
            rho: pick(&p.rho, which),
            rho_prev: pick(&p.rho_prev, which),
            press: pick(&p.press, which),
            kind: pick(&p.kind, which),
            id: pick(&p.id, which),
            ghost: if p.ghost.is_empty() {
                Vec::new()
            } else {
                pick(&p.ghost, which)
            },
        }
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Appends the parcel's particles to `p`, and sizes the per-step columns `p` keeps
    /// (keys, rates, XSPH's velocity, Symplectic's r^n) to the new count: their values
    /// are whatever the next step writes.
    pub fn append_to(&self, p: &mut Particles) {
        p.pos.extend_from_slice(&self.pos);
        p.vel.extend_from_slice(&self.vel);
        p.vel_prev.extend_from_slice(&self.vel_prev);
        p.rho.extend_from_slice(&self.rho);
        p.rho_prev.extend_from_slice(&self.rho_prev);
        p.press.extend_from_slice(&self.press);
        p.kind.extend_from_slice(&self.kind);
        p.id.extend_from_slice(&self.id);
        if !p.ghost.is_empty() || !self.ghost.is_empty() {
            p.ghost.extend_from_slice(&self.ghost);
        }
        let n = p.len();
        p.key.resize(n, 0);
        p.acc.resize(n, Vec3::ZERO);
        p.drho.resize(n, 0.0);
        p.visc_max.resize(n, 0.0);
        if !p.vel_move.is_empty() {
            p.vel_move.resize(n, Vec3::ZERO);
        }
        if !p.pos_prev.is_empty() {
            p.pos_prev.resize(n, Vec3::ZERO);
        }
    }

    /// The count, whether ghost offsets follow, then each column's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(16 + self.len() * 64);
        out.extend_from_slice(&(self.len() as u64).to_le_bytes());
        out.extend_from_slice(&(!self.ghost.is_empty() as u64).to_le_bytes());
        out.extend_from_slice(bytemuck::cast_slice(&self.pos));
        out.extend_from_slice(bytemuck::cast_slice(&self.vel));
        out.extend_from_slice(bytemuck::cast_slice(&self.vel_prev));
        out.extend_from_slice(bytemuck::cast_slice(&self.rho));
        out.extend_from_slice(bytemuck::cast_slice(&self.rho_prev));
        out.extend_from_slice(bytemuck::cast_slice(&self.press));
        out.extend_from_slice(bytemuck::cast_slice(&self.kind));
        out.extend_from_slice(bytemuck::cast_slice(&self.id));
        out.extend_from_slice(bytemuck::cast_slice(&self.ghost));
        out
    }

    /// The parcel `to_bytes` wrote; an empty message is an empty parcel.
    pub fn from_bytes(bytes: &[u8]) -> Result<Parcel, ParcelError> {
        if bytes.is_empty() {
            return Ok(Parcel::default());
        }
        let mut at = 0;
        let mut next = |size: usize, what: &'static str| -> Result<&[u8], ParcelError> {
            let end = at + size;
            let piece = bytes.get(at..end).ok_or(ParcelError {
                len: bytes.len(),
                needed: end,
                what,
            })?;
            at = end;
            Ok(piece)
        };
        let word = |b: &[u8]| u64::from_le_bytes(b.try_into().expect("8 bytes"));
        let n = word(next(8, "the count")?) as usize;
        let ghost = word(next(8, "the ghost flag")?) != 0;
        let v3 = n * 12;
        let s = n * 4;
        Ok(Parcel {
            pos: bytemuck::pod_collect_to_vec(next(v3, "pos")?),
            vel: bytemuck::pod_collect_to_vec(next(v3, "vel")?),
            vel_prev: bytemuck::pod_collect_to_vec(next(v3, "vel_prev")?),
            rho: bytemuck::pod_collect_to_vec(next(s, "rho")?),
            rho_prev: bytemuck::pod_collect_to_vec(next(s, "rho_prev")?),
            press: bytemuck::pod_collect_to_vec(next(s, "press")?),
            kind: bytemuck::pod_collect_to_vec(next(s, "kind")?),
            id: bytemuck::pod_collect_to_vec(next(s, "id")?),
            ghost: if ghost {
                bytemuck::pod_collect_to_vec(next(v3, "ghost")?)
            } else {
                Vec::new()
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn store(n: usize, ghost: bool) -> Particles {
        let mut p = Particles::default();
        for i in 0..n {
            let kind = if i % 3 == 0 {
                Kind::BOUNDARY
            } else {
                Kind::FLUID
            };
            p.push(
                kind,
                Vec3::new(i as f32, 0.5, -1.0),
                1000.0 + i as f32,
                i as f32,
            );
            p.vel[i] = Vec3::splat(0.1 * i as f32);
        }
        if ghost {
            p.ghost = (0..n).map(|i| Vec3::new(0.0, -(i as f32), 0.0)).collect();
        }
        p.size_transients(true);
        p
    }

    #[test]
    fn a_parcel_goes_through_bytes_and_lands_whole_at_the_end_of_another_store() {
        for ghost in [false, true] {
            let from = store(10, ghost);
            let parcel = Parcel::take(&from, &[7, 2, 9]);
            assert_eq!(parcel.id, vec![7, 2, 9]);
            let bytes = parcel.to_bytes();
            assert_eq!(Parcel::from_bytes(&bytes).unwrap(), parcel);
            let mut to = store(4, ghost);
            parcel.append_to(&mut to);
            assert_eq!(to.len(), 7);
            assert_eq!(to.id[4..], [7, 2, 9]);
            assert_eq!(to.pos[5], from.pos[2]);
            assert_eq!(to.vel[6], from.vel[9]);
            assert_eq!(to.kind[4], from.kind[7]);
            for len in [to.key.len(), to.acc.len(), to.drho.len(), to.vel_move.len()] {
                assert_eq!(len, 7);
            }
            assert_eq!(to.ghost.len(), if ghost { 7 } else { 0 });
            for cut in [1, 15, bytes.len() - 1] {
                let err = Parcel::from_bytes(&bytes[..cut]).unwrap_err();
                assert_eq!(err.len, cut);
                assert!(err.needed > cut, "{err}");
            }
        }
        assert!(Parcel::from_bytes(&[]).unwrap().is_empty());
    }

    /// What a rank does at the end of a step: drop the halo it appended and the
    /// particles it sent away, keeping the rest in order in every column.
    #[test]
    fn retain_keeps_the_flagged_particles_in_every_column() {
        let mut p = store(6, true);
        let keep = [true, false, true, true, false, true];
        let want = Parcel::take(&p, &[0, 2, 3, 5]);
        p.retain(&keep);
        assert_eq!(Parcel::take(&p, &[0, 1, 2, 3]), want);
        for len in [
            p.key.len(),
            p.acc.len(),
            p.drho.len(),
            p.visc_max.len(),
            p.vel_move.len(),
        ] {
            assert_eq!(len, 4);
        }
    }
}
