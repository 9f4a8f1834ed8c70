use sluice_engine::gpu::{GpuColumns, Kernel};
use sluice_engine::{StepError, System, View};

/// Dynamic boundary condition: the density rate of boundary particles from their fluid
/// neighbours (continuity only; they receive no momentum update). Absent from a scene
/// without boundary particles.
#[derive(Default)]
pub struct Confine {
    gpu: Option<Kernel>,
}

impl System for Confine {
    sluice_engine::declared!("confine", Pi, reads [Position, Velocity, CellKey, CellBegin],
        writes [DensityRate, Pairs], gpu);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let range = v.boundary_range();
        *v.pairs.get_mut() += super::confine(
            v.params,
            v.grid,
            v.cell_begin.get(),
            &super::Columns {
                pos: v.pos.get(),
                vel: v.vel.get(),
                key: v.key.get(),
            },
            &mut v.drho.get_mut()[range],
            v.lanes,
        );
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| super::kernel(&g.ctx));
        kernel.dispatch_over(g, v.len as u32, |_| None);
        Ok(())
    }
}
