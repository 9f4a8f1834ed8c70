use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

/// Dynamic boundary condition: the density rate of boundary particles from their fluid
/// neighbours (continuity only; they receive no momentum update). Absent from a scene
/// without boundary particles.
pub struct Confine {
    info: SystemInfo,
    gpu: Option<super::ConfineGpu>,
}

impl Default for Confine {
    fn default() -> Confine {
        Confine {
            info: declare!("confine", Pi)
                .reads(&[
                    Field::Position,
                    Field::Velocity,
                    Field::CellKey,
                    Field::CellBegin,
                ])
                .writes(&[Field::DensityRate, Field::ViscMax, Field::Pairs])
                .gpu(),
            gpu: None,
        }
    }
}

impl System for Confine {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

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
            &mut v.drho.get_mut()[range.clone()],
            &mut v.visc_max.get_mut()[range],
        );
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::ConfineGpu::new(&g.ctx));
        let columns = g.columns_for(super::BINDINGS);
        kernel.dispatch(&g.ctx, v.len, columns, g.counters());
        Ok(())
    }
}
