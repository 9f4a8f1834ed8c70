use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

/// Interaction: momentum (pressure, artificial viscosity, gravity) and continuity for
/// every fluid particle, against fluid and boundary neighbours; and the XSPH velocity
/// when the scene has XSPH on.
pub struct Interact {
    pub xsph: bool,
    /// Per-particle P / rho^2 and sound speed, rebuilt every step.
    state: Vec<[f32; 2]>,
    gpu: Option<super::InteractGpu>,
}

impl Interact {
    pub fn new(xsph: bool) -> Interact {
        Interact {
            xsph,
            state: Vec::new(),
            gpu: None,
        }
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
    writes: &[Field::Acceleration, Field::DensityRate, Field::ViscMax],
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
    ],
};

impl System for Interact {
    fn info(&self) -> &'static SystemInfo {
        if self.xsph { &INFO_XSPH } else { &INFO }
    }

    fn span(&self) -> tracing::Span {
        system_span!("interact", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let range = s.fluid_range();
        let p = &mut s.particles;
        let out = super::Rates {
            acc: &mut p.acc[range.clone()],
            drho: &mut p.drho[range.clone()],
            visc_max: &mut p.visc_max[range.clone()],
            vel_move: if self.xsph {
                &mut p.vel_move[range.clone()]
            } else {
                &mut []
            },
        };
        let cols = crate::neighbours::Columns {
            pos: &p.pos,
            vel: &p.vel,
            rho: &p.rho,
            press: &p.press,
            key: &p.key,
        };
        s.pairs += super::interact(
            &s.params,
            &s.grid,
            &s.cell_begin,
            &cols,
            range.start,
            out,
            &mut self.state,
        );
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::InteractGpu::new(&g.ctx));
        let columns = g.columns_where(super::BINDINGS, |f| f != Field::MoveVelocity || self.xsph);
        kernel.dispatch(&g.ctx, s.particles.len(), columns, g.counters());
        Ok(())
    }
}
