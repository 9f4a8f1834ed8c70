use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

/// Sort by cell: the stable permutation that orders particles by key.
#[derive(Default)]
pub struct Sort {
    counts: Vec<u32>,
}

static INFO: SystemInfo = SystemInfo {
    name: "sort",
    category: Category::Nl,
    reads: &[Field::CellKey],
    writes: &[Field::Order],
};

impl System for Sort {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("sort", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        super::sort(
            &s.particles.key,
            s.grid.nkeys(),
            &mut self.counts,
            &mut s.order,
        );
        Ok(())
    }
}
