use std::sync::Arc;

use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

use crate::link::Link;

/// Interaction: momentum (pressure, artificial viscosity, gravity) and continuity for
/// every fluid particle, against fluid and boundary neighbours; and the XSPH velocity
/// when the scene has XSPH on; and density diffusion in the continuity when the scene
/// has it.
pub struct Interact {
    xsph: bool,
    info: SystemInfo,
    pub diffusion: Option<super::DiffusionRule>,
    scratch: super::Scratch,
    gpu: Option<super::InteractGpu>,
    /// On one rank of a distributed run: the halo `exchange` appended, whose rates are
    /// left out (`Scope::halo`).
    link: Option<Arc<Link>>,
    halo: Vec<bool>,
}

impl Interact {
    pub fn new(xsph: bool) -> Interact {
        let info = declare!("interact", Pi,
            reads [Position, Velocity, Density, Pressure, CellKey, CellBegin],
            writes [Acceleration, DensityRate, ViscMax, Pairs], gpu)
        .writes_if(xsph, &[Field::MoveVelocity]);
        Interact {
            xsph,
            info,
            diffusion: None,
            scratch: super::Scratch::default(),
            gpu: None,
            link: None,
            halo: Vec::new(),
        }
    }

    /// The same with density diffusion by `rule` (None: without).
    pub fn with_diffusion(mut self, rule: Option<super::DiffusionRule>) -> Interact {
        self.diffusion = rule;
        self
    }

    /// The same on one rank of a distributed run: the halo's rates are not computed
    /// and its pairs not counted (its owner counts them), which takes the halo's share
    /// of the step off each rank and makes the summed pair count the one process's.
    pub fn on_rank(mut self, link: Arc<Link>) -> Interact {
        self.info = self.info.reads(&[Field::Order]);
        self.link = Some(link);
        self
    }
}

impl System for Interact {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let range = v.fluid_range();
        let out = super::Rates {
            acc: &mut v.acc.get_mut()[range.clone()],
            drho: &mut v.drho.get_mut()[range.clone()],
            visc_max: &mut v.visc_max.get_mut()[range.clone()],
            vel_move: if self.xsph {
                &mut v.vel_move.get_mut()[range.clone()]
            } else {
                &mut []
            },
        };
        let cols = super::Columns {
            pos: v.pos.get(),
            vel: v.vel.get(),
            rho: v.rho.get(),
            press: v.press.get(),
            key: v.key.get(),
        };
        if let Some(link) = &self.link {
            link.mark_halo(&v.order.get()[range.clone()], &mut self.halo);
        }
        let scope = super::Scope {
            first: range.start,
            diffusion: self.diffusion,
            lanes: v.lanes,
            halo: &self.halo,
        };
        *v.pairs.get_mut() += super::interact_with(
            v.params,
            v.grid,
            v.cell_begin.get(),
            &cols,
            &scope,
            out,
            &mut self.scratch,
        );
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let diffusion = self.diffusion;
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::InteractGpu::with_diffusion(&g.ctx, diffusion));
        let halo_from = self.link.as_ref().map(|l| l.owned() as u32);
        kernel.dispatch(g, v.len, self.xsph, halo_from);
        Ok(())
    }
}
