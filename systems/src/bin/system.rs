use sluice_engine::gpu::{GpuColumns, Kernel};
use sluice_engine::{Category, Field, StepError, System, SystemInfo, View};

/// Cell binning: the sort key of every particle from its cell and kind.
#[derive(Default)]
pub struct Bin {
    gpu: Option<Kernel>,
}

static INFO: SystemInfo = SystemInfo {
    name: "bin",
    category: Category::Nl,
    reads: &[Field::Position, Field::Kind],
    writes: &[Field::CellKey],
};

impl System for Bin {
    sluice_engine::declared!("bin", INFO, gpu);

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
