use sluice_engine::gpu::{GpuColumns, Kernel};
use sluice_engine::{StepError, System, View};

/// Cell binning: the sort key of every particle from its cell and kind.
#[derive(Default)]
pub struct Bin {
    gpu: Option<Kernel>,
}

impl System for Bin {
    sluice_engine::declared!("bin", Nl, reads [Position, Kind], writes [CellKey], gpu);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        super::bin(v.grid, v.pos.get(), v.kind.get(), v.key.get_mut());
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| super::kernel(&g.ctx));
        kernel.dispatch_over(g, v.len as u32, |_| None);
        Ok(())
    }
}
