use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

/// Cell begin/end: the first sorted index of every key.
pub struct Tabulate {
    info: SystemInfo,
    gpu: Option<super::TabulateGpu>,
}

impl Default for Tabulate {
    fn default() -> Tabulate {
        Tabulate {
            info: declare!("tabulate", Nl)
                .reads(&[Field::CellKey])
                .writes(&[Field::CellBegin])
                .gpu(),
            gpu: None,
        }
    }
}

impl System for Tabulate {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        super::tabulate(v.key.get(), v.cell_begin.get_mut());
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::TabulateGpu::new(&g.ctx));
        kernel.dispatch(
            &g.ctx,
            v.len,
            v.cell_begin.get().len(),
            g.buffer(Field::CellKey),
            g.buffer(Field::CellBegin),
        );
        Ok(())
    }
}
