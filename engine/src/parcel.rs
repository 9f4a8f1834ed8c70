//! A parcel: some particles' persistent columns, as bytes, so that any transport
//! carries them (`comm::Comm::swap`). A rank sends one to each neighbour every step
//! (its particles within the halo of their cut, which the neighbour appends as its
//! halo) and another with the particles that crossed the cut (which the neighbour
//! adopts). In memory a parcel is a `Particles` whose per-step columns are empty
//! (`Particles::take`, `Particles::append`).

use crate::particles::Particles;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a parcel of {len} bytes is cut short: {needed} bytes needed for {what}")]
pub struct ParcelError {
    pub len: usize,
    pub needed: usize,
    pub what: &'static str,
}

/// The count, whether ghost offsets follow, then each persistent column's bytes.
pub fn to_bytes(p: &Particles) -> Vec<u8> {
    let mut out = Vec::with_capacity(16 + p.len() * 64);
    out.extend_from_slice(&(p.len() as u64).to_le_bytes());
    out.extend_from_slice(&(!p.ghost.is_empty() as u64).to_le_bytes());
    out.extend_from_slice(bytemuck::cast_slice(&p.pos));
    out.extend_from_slice(bytemuck::cast_slice(&p.vel));
    out.extend_from_slice(bytemuck::cast_slice(&p.vel_prev));
    out.extend_from_slice(bytemuck::cast_slice(&p.rho));
    out.extend_from_slice(bytemuck::cast_slice(&p.rho_prev));
    out.extend_from_slice(bytemuck::cast_slice(&p.press));
    out.extend_from_slice(bytemuck::cast_slice(&p.kind));
    out.extend_from_slice(bytemuck::cast_slice(&p.id));
    out.extend_from_slice(bytemuck::cast_slice(&p.ghost));
    out
}

/// The parcel `to_bytes` wrote; an empty message is an empty parcel.
pub fn from_bytes(bytes: &[u8]) -> Result<Particles, ParcelError> {
    if bytes.is_empty() {
        return Ok(Particles::default());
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
    let (v3, s) = (n * 12, n * 4);
    Ok(Particles {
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
        ..Particles::default()
    })
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::particles::Kind;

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
        p.size_transients(true, false);
        p
    }

    #[test]
    fn a_parcel_goes_through_bytes_and_lands_whole_at_the_end_of_another_store() {
        for ghost in [false, true] {
            let from = store(10, ghost);
            let parcel = from.take(&[7, 2, 9]);
            assert_eq!(parcel.id, vec![7, 2, 9]);
            assert!(parcel.acc.is_empty() && parcel.key.is_empty());
            let bytes = to_bytes(&parcel);
            assert_eq!(from_bytes(&bytes).unwrap(), parcel);
            let mut to = store(4, ghost);
            to.append(&parcel);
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
                let err = from_bytes(&bytes[..cut]).unwrap_err();
                assert_eq!(err.len, cut);
                assert!(err.needed > cut, "{err}");
            }
        }
        assert!(from_bytes(&[]).unwrap().is_empty());
    }

    /// What a rank does at the end of a step: drop the halo it appended and the
    /// particles it sent away, keeping the rest in order in every column.
    #[test]
    fn retain_keeps_the_flagged_particles_in_every_column() {
        let mut p = store(6, true);
        let keep = [true, false, true, true, false, true];
        let want = p.take(&[0, 2, 3, 5]);
        p.retain(&keep);
        assert_eq!(p.take(&[0, 1, 2, 3]), want);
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
