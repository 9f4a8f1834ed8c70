use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

/// Cell binning: the sort key of every particle from its cell and kind.
#[derive(Default)]
pub struct Bin {
    gpu: Option<super::BinGpu>,
}

static INFO: SystemInfo = SystemInfo {
    name: "bin",
    category: Category::Nl,
    reads: &[Field::Position, Field::Kind],
    writes: &[Field::CellKey],
};

impl System for Bin {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("bin", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let p = &mut s.particles;
        super::bin(&s.grid, &p.pos, &p.kind, &mut p.key);
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| super::BinGpu::new(&g.ctx));
        kernel.dispatch(&g.ctx, s.particles.len(), g.columns_for(super::BINDINGS));
        Ok(())
    }
}
