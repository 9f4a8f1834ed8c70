use std::sync::Arc;

use sluice_engine::gpu::GpuColumns;
use sluice_engine::parcel;
use sluice_engine::particles::Kind;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

use crate::link::{Halo, Link, adopt, give_back, lend};
use crate::pick;

/// Exchange: sends each neighbour this rank's particles within the halo width of the
/// cut between them, and appends what they send as this rank's halo. The halo's own
/// rates would come out wrong (its far neighbours are not here): `interact` and `confine`
/// leave them zero, which keeps them out of dt, and `migrate` drops the halo at the end
/// of the step. Every
/// persistent column travels: the step reads them all for its own particles. The GPU
/// twin picks the halo on the GPU and downloads only it, and uploads only what the
/// neighbours sent.
pub struct Exchange {
    info: SystemInfo,
    link: Arc<Link>,
    columns: Vec<Field>,
    gpu: Option<super::ExchangeGpu>,
}

impl Exchange {
    /// `columns`: every particle column of the run (`link::columns`).
    pub fn new(link: Arc<Link>, columns: &[Field]) -> Exchange {
        let info = declare!("exchange", Comm, gpu).writes(columns);
        Exchange {
            info,
            link,
            columns: columns.to_vec(),
            gpu: None,
        }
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
            ids: p.id[owned..].to_vec(),
        });
        give_back(v, p);
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let rank = self.link.rank();
        let owned = v.len;
        self.link.set_owned(owned);
        let twin = self
            .gpu
            .get_or_insert_with(|| super::ExchangeGpu::new(&g.ctx));
        twin.band
            .set(&g.ctx, 0, &super::Band::of(&self.link.cut(), rank));
        let [down, up, _] = twin.picker.sort(g, owned, twin.band.binding(0));
        let persistent = pick::persistent(&self.columns);
        let mut out = twin.picker.parcels(g, &[(0, down), (1, up)], &persistent);
        let (up, down) = (out.pop(), out.pop());
        let (down, up) = (down.unwrap_or_default(), up.unwrap_or_default());
        let bytes = (parcel::to_bytes(&down.0), parcel::to_bytes(&up.0));
        let (from_low, from_high) = self.link.comm.swap(bytes.0, bytes.1);
        let mut halo = sluice_engine::Particles::default();
        let what = "the halo from a neighbour";
        adopt(&mut halo, (from_low, Vec::new()), v.step, rank, what)?;
        let low = owned + halo.len();
        pick::append(g, owned, &halo, &self.columns);
        let mut high = sluice_engine::Particles::default();
        adopt(&mut high, (Vec::new(), from_high), v.step, rank, what)?;
        pick::append(g, low, &high, &self.columns);
        let end = low + high.len();
        let mut p = lend(v);
        p.resize(&self.columns, end);
        give_back(v, p);
        self.link.set_halo(Halo {
            sent: (down.1, up.1),
            from_low: owned..low,
            from_high: low..end,
            ids: [halo.id, high.id].concat(),
        });
        Ok(())
    }
}
