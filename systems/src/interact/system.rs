use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, StepError, System, SystemInfo, View, system_span};

/// Interaction: momentum (pressure, artificial viscosity, gravity) and continuity for
/// every fluid particle, against fluid and boundary neighbours; and the XSPH velocity
/// when the scene has XSPH on; and density diffusion in the continuity when the scene
/// has it.
pub struct Interact {
    pub xsph: bool,
    pub diffusion: Option<super::DiffusionRule>,
    /// Each particle's P / rho^2 and sound speed, computed once a step for all its pairs.
    pressure_terms: Vec<[f32; 2]>,
    gpu: Option<super::InteractGpu>,
}

impl Interact {
    pub fn new(xsph: bool) -> Interact {
        Interact {
            xsph,
            diffusion: None,
            pressure_terms: Vec::new(),
            gpu: None,
        }
    }

    /// The same with density diffusion by `rule` (None: without).
    pub fn with_diffusion(mut self, rule: Option<super::DiffusionRule>) -> Interact {
        self.diffusion = rule;
        self
    }
}

const READS: &[Field] = &[
    Field::Position,
    Field::Velocity,
    Field::Density,
    Field::Pressure,
    Field::CellKey,
    Field::CellBegin,
];

static INFO: SystemInfo = SystemInfo {
    name: "interact",
    category: Category::Pi,
    reads: READS,
    writes: &[
        Field::Acceleration,
        Field::DensityRate,
        Field::ViscMax,
        Field::Pairs,
    ],
};

static INFO_XSPH: SystemInfo = SystemInfo {
    name: "interact",
    category: Category::Pi,
    reads: READS,
    writes: &[
        Field::Acceleration,
        Field::DensityRate,
        Field::ViscMax,
        Field::MoveVelocity,
        Field::Pairs,
    ],
};

impl System for Interact {
    fn info(&self) -> &'static SystemInfo {
        if self.xsph { &INFO_XSPH } else { &INFO }
    }

    fn span(&self) -> tracing::Span {
        system_span!("interact", INFO.category)
    }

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
        let scope = super::Scope {
            first: range.start,
            diffusion: self.diffusion,
        };
        *v.pairs.get_mut() += super::interact_with(
            v.params,
            v.grid,
            v.cell_begin.get(),
            &cols,
            &scope,
            out,
            &mut self.pressure_terms,
        );
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let diffusion = self.diffusion;
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::InteractGpu::with_diffusion(&g.ctx, diffusion));
        kernel.dispatch(g, v.len, self.xsph);
        Ok(())
    }
}
