use sluice_engine::gpu::GpuColumns;
use sluice_engine::{StepError, System, View};

/// Cell binning: the sort key of every particle from its cell and kind.
#[derive(Default)]
pub struct Bin {
    gpu: Option<super::BinGpu>,
}

impl System for Bin {
    sluice_engine::declared!("bin", Nl, reads [Position, Kind], writes [CellKey], gpu);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        super::bin(v.grid, v.pos.get(), v.kind.get(), v.key.get_mut());
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| super::BinGpu::new(&g.ctx));
        kernel.dispatch(&g.ctx, v.len, g.columns_for(super::BINDINGS));
        Ok(())
    }
}
