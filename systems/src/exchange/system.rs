use std::sync::Arc;

use sluice_engine::parcel;
use sluice_engine::particles::Kind;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

use crate::link::{Halo, Link, adopt, give_back, lend};

/// Exchange: sends each neighbour this rank's particles within the halo width of the
/// cut between them, and appends what they send as this rank's halo. The halo's own
/// rates would come out wrong (its far neighbours are not here): `interact` and `confine`
/// leave them zero, which keeps them out of dt, and `migrate` drops the halo at the end
/// of the step. Every
/// persistent column travels: the step reads them all for its own particles.
pub struct Exchange {
    info: SystemInfo,
    link: Arc<Link>,
}

impl Exchange {
    /// `columns`: every particle column of the run (`link::columns`).
    pub fn new(link: Arc<Link>, columns: &[Field]) -> Exchange {
        let info = declare!("exchange", Comm).writes(columns);
        Exchange { info, link }
    }
}

impl System for Exchange {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let mut p = lend(v);
        let rank = self.link.rank();
        self.link.set_owned(p.len());
        let live: Vec<usize> = (0..p.len())
            .filter(|&i| p.kind[i] != Kind::EXCLUDED)
            .collect();
        let live_pos: Vec<_> = live.iter().map(|&i| p.pos[i]).collect();
        let (down, up) = self.link.cut().halo_out(rank, &live_pos);
        let sent: (Vec<usize>, Vec<usize>) = (
            down.into_iter().map(|k| live[k]).collect(),
            up.into_iter().map(|k| live[k]).collect(),
        );
        let pick = |which: &[usize]| parcel::to_bytes(&p.take(which));
        let (down, up) = (pick(&sent.0), pick(&sent.1));
        let (from_low, from_high) = self.link.comm.swap(down, up);
        let what = "the halo from a neighbour";
        let owned = p.len();
        adopt(&mut p, (from_low, Vec::new()), v.step, rank, what)?;
        let low = p.len();
        adopt(&mut p, (Vec::new(), from_high), v.step, rank, what)?;
        self.link.set_halo(Halo {
            sent,
            from_low: owned..low,
            from_high: low..p.len(),
        });
        give_back(v, p);
        Ok(())
    }
}
