use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

/// Cell binning: the sort key of every particle from its cell and kind.
pub struct Bin {
    info: SystemInfo,
    gpu: Option<super::BinGpu>,
}

impl Default for Bin {
    fn default() -> Bin {
        Bin {
            info: declare!("bin", Nl)
                .reads(&[Field::Position, Field::Kind])
                .writes(&[Field::CellKey])
                .gpu(),
            gpu: None,
        }
    }
}

impl System for Bin {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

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
