use sluice_engine::gpu::GpuColumns;
use sluice_engine::{StepError, System, View};

/// Cell begin/end: the first sorted index of every key.
#[derive(Default)]
pub struct Tabulate {
    gpu: Option<super::TabulateGpu>,
}

impl System for Tabulate {
    sluice_engine::declared!("tabulate", Nl, reads[CellKey], writes[CellBegin], gpu);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        super::tabulate(v.key.get(), v.cell_begin.get_mut());
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::TabulateGpu::new(&g.ctx));
        kernel.dispatch(g, v.len, v.cell_begin.get().len());
        Ok(())
    }
}
