use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

/// Cell begin/end: the first sorted index of every key.
pub struct Tabulate;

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

    /// `Tabulate` is a unit struct (its callers build it as a value), so it has nowhere
    /// to keep its kernel and builds it on every call.
    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        super::TabulateGpu::new(&g.ctx).dispatch(
            &g.ctx,
            s.particles.len(),
            s.cell_begin.len(),
            g.buffer(Field::CellKey),
            g.buffer(Field::CellBegin),
        );
        Ok(())
    }
}
