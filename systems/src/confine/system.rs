use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

/// Dynamic boundary condition: the density rate of boundary particles from their fluid
/// neighbours (continuity only; they receive no momentum update). Absent from a scene
/// without boundary particles.
#[derive(Default)]
pub struct Confine {
    gpu: Option<super::ConfineGpu>,
}

static INFO: SystemInfo = SystemInfo {
    name: "confine",
    category: Category::Pi,
    reads: &[
        Field::Position,
        Field::Velocity,
        Field::CellKey,
        Field::CellBegin,
    ],
    writes: &[Field::DensityRate, Field::ViscMax],
};

impl System for Confine {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("confine", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let range = s.boundary_range();
        let p = &mut s.particles;
        s.pairs += super::confine(
            &s.params,
            &s.grid,
            &s.cell_begin,
            &crate::neighbours::Columns {
                pos: &p.pos,
                vel: &p.vel,
                rho: &p.rho,
                press: &p.press,
                key: &p.key,
            },
            &mut p.drho[range.clone()],
            &mut p.visc_max[range],
        );
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::ConfineGpu::new(&g.ctx));
        let columns = g.columns_for(super::BINDINGS);
        kernel.dispatch(&g.ctx, s.particles.len(), columns, g.counters());
        Ok(())
    }
}
