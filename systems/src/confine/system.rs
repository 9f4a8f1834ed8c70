use std::sync::Arc;

use sluice_engine::gpu::GpuColumns;
use sluice_engine::{StepError, System, SystemInfo, View, declare};

use crate::link::Link;

/// Dynamic boundary condition: the density rate of boundary particles from their fluid
/// neighbours (continuity only; they receive no momentum update). Absent from a scene
/// without boundary particles.
pub struct Confine {
    info: SystemInfo,
    gpu: Option<super::ConfineGpu>,
    /// On one rank of a distributed run: the halo, left out (`Interact::on_rank`).
    link: Option<Arc<Link>>,
    halo: Vec<bool>,
}

impl Default for Confine {
    fn default() -> Confine {
        let info = declare!("confine", Pi, reads [Position, Velocity, CellKey, CellBegin],
            writes [DensityRate, Pairs], gpu);
        Confine {
            info,
            gpu: None,
            link: None,
            halo: Vec::new(),
        }
    }
}

impl Confine {
    /// The same on one rank of a distributed run (`Interact::on_rank`).
    pub fn on_rank(mut self, link: Arc<Link>) -> Confine {
        self.info = self.info.reads(&[sluice_engine::Field::Order]);
        self.link = Some(link);
        self
    }
}

impl System for Confine {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let range = v.boundary_range();
        if let Some(link) = &self.link {
            link.mark_halo(&v.order.get()[range.clone()], &mut self.halo);
        }
        *v.pairs.get_mut() += super::confine(
            v.params,
            v.grid,
            v.cell_begin.get(),
            &super::Columns {
                pos: v.pos.get(),
                vel: v.vel.get(),
                key: v.key.get(),
                halo: &self.halo,
            },
            &mut v.drho.get_mut()[range],
            v.lanes,
        );
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::ConfineGpu::new(&g.ctx));
        let halo_from = self.link.as_ref().map(|l| l.owned() as u32);
        kernel.dispatch(g, v.len, halo_from);
        Ok(())
    }
}
