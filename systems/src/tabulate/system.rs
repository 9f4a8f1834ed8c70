use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

/// Cell begin/end: the first sorted index of every key.
#[derive(Default)]
pub struct Tabulate {
    gpu: Option<super::TabulateGpu>,
}

static INFO: SystemInfo = SystemInfo {
    name: "tabulate",
    category: Category::Nl,
    reads: &[Field::CellKey],
    writes: &[Field::CellBegin],
};

impl System for Tabulate {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("tabulate", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        super::tabulate(&s.particles.key, &mut s.cell_begin);
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::TabulateGpu::new(&g.ctx));
        kernel.dispatch(
            &g.ctx,
            s.particles.len(),
            s.cell_begin.len(),
            g.buffer(Field::CellKey),
            g.buffer(Field::CellBegin),
        );
        Ok(())
    }
}
