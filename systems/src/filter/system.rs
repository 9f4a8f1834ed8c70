use sluice_engine::gpu::GpuColumns;
use sluice_engine::{
    Category, Field, Schedule, SimState, StepError, System, SystemInfo, system_span,
};

use crate::neighbours::Columns;

/// Shepard density filter, every N_f steps: re-normalises the fluid densities (and so
/// their pressures). Absent when the scene switches it off.
pub struct Filter {
    every: u32,
    rho: Vec<f32>,
    gpu: Option<super::FilterGpu>,
}

impl Filter {
    pub fn new(every: u32) -> Filter {
        Filter {
            every,
            rho: Vec::new(),
            gpu: None,
        }
    }
}

static INFO: SystemInfo = SystemInfo {
    name: "filter",
    category: Category::Pi,
    reads: &[
        Field::Position,
        Field::Density,
        Field::CellKey,
        Field::CellBegin,
    ],
    writes: &[Field::Density, Field::Pressure],
};

impl System for Filter {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("filter", INFO.category)
    }

    fn schedule(&self) -> Schedule {
        Schedule::Every(self.every)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let range = s.fluid_range();
        let p = &mut s.particles;
        let cols = Columns::of(p);
        super::filter(
            &s.params,
            &s.grid,
            &s.cell_begin,
            &cols,
            range.clone(),
            &mut self.rho,
        );
        p.rho[range.clone()].copy_from_slice(&self.rho);
        super::update_pressure(&s.params, &p.rho[range.clone()], &mut p.press[range]);
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::FilterGpu::new(&g.ctx));
        let columns = g.columns_for(super::BINDINGS);
        kernel.dispatch(&g.ctx, s.particles.len(), columns);
        Ok(())
    }
}
