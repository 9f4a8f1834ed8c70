use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

/// Sort by cell: the stable permutation that orders particles by key.
#[derive(Default)]
pub struct Sort {
    counts: Vec<u32>,
    gpu: Option<super::SortGpu>,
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

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let n = s.particles.len();
        // The executor sized the GPU's order from the host's column, which is empty
        // before the first sort and too long after exclusions; a download copies back as
        // many entries as the host column holds, so it must hold n. Its contents are
        // stale either way once the GPU writes the order.
        if s.order.len() != n {
            s.order.resize(n, 0);
            if g.buffer(Field::Order).size() < 4 * n as u64 {
                // Marking the resized host column as written makes `to_device` allocate
                // a buffer of its new size (one upload, on the first step only).
                g.wrote(Field::Order, false);
                g.to_device(s, Field::Order);
            }
        }
        let kernel = self.gpu.get_or_insert_with(|| super::SortGpu::new(&g.ctx));
        kernel.dispatch(
            &g.ctx,
            n,
            s.grid.nkeys(),
            g.buffer(Field::CellKey),
            g.buffer(Field::Order),
        );
        Ok(())
    }
}
