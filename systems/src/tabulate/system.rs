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
}
