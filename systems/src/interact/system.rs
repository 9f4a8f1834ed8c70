use std::sync::Arc;

use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

use crate::link::{CutLayers, Link};
use crate::neighbours::cell_of;

/// Which of a rank's fluid particles a sweep computes. A distributed run splits the
/// interaction around the refresh of the halo before it (`assemble`): the interior
/// first, while the refresh's messages travel, then the cut layers once they have
/// landed. A particle's sums are the same in either half, so the split changes no bit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Part {
    #[default]
    All,
    /// The owned particles outside the cut layers (`CutLayers`).
    Interior,
    /// The particles in the cut layers, the halo among them (which get no rates).
    CutLayers,
}

impl Part {
    /// Whether a sweep of this part leaves a particle whose cell is `in_layers` or not.
    fn leaves(self, in_layers: bool) -> bool {
        match self {
            Part::All => false,
            Part::Interior => in_layers,
            Part::CutLayers => !in_layers,
        }
    }

    /// `Sweep::part` in `shaders/interact.wgsl`.
    pub fn bits(self) -> u32 {
        self as u32
    }
}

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
    part: Part,
    /// `Scope::leave`, for a part other than `All`.
    leave: Vec<bool>,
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
            part: Part::All,
            leave: Vec::new(),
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

    /// The same, computing only `part` of a rank's particles (on one rank: `on_rank`
    /// first).
    pub fn part(mut self, part: Part) -> Interact {
        self.part = part;
        self
    }

    /// The cut layers a sweep of a part other than `All` tells its particles by.
    fn layers(&self) -> Option<CutLayers> {
        match (self.part, &self.link) {
            (Part::All, _) | (_, None) => None,
            (_, Some(link)) => Some(link.cut_layers()),
        }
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
        self.leave.clear();
        if let Some(layers) = self.layers() {
            let part = self.part;
            let leaves = |&k: &u32| part.leaves(layers.holds(cell_of(v.grid, k)));
            self.leave
                .extend(v.key.get()[range.clone()].iter().map(leaves));
        }
        let scope = super::Scope {
            first: range.start,
            diffusion: self.diffusion,
            lanes: v.lanes,
            halo: &self.halo,
            leave: &self.leave,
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
        let part = self.layers().map(|l| (self.part, l));
        let diffusion = self.diffusion;
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::InteractGpu::with_diffusion(&g.ctx, diffusion));
        let halo_from = self.link.as_ref().map(|l| l.owned() as u32);
        kernel.dispatch(g, v.len, self.xsph, halo_from, part);
        Ok(())
    }
}
