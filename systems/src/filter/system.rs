use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Schedule, StepError, System, View};

/// Shepard density filter, every N_f steps: re-normalises the fluid densities (and so
/// their pressures). Absent when the scene switches it off.
pub struct Filter {
    every: u32,
    rho: Vec<f32>,
    gpu: Option<super::FilterGpu>,
}

impl Filter {
    pub fn new(every: u32) -> Filter {
        Filter {
            every,
            rho: Vec::new(),
            gpu: None,
        }
    }
}

impl System for Filter {
    sluice_engine::declared!("filter", Pi, reads [Position, Density, CellKey, CellBegin],
        writes [Density, Pressure], gpu);

    fn schedule(&self) -> Schedule {
        Schedule::Every(self.every)
    }

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let range = v.fluid_range();
        let cols = super::Columns {
            pos: v.pos.get(),
            rho: v.rho.get(),
            key: v.key.get(),
        };
        super::filter(
            v.params,
            v.grid,
            v.cell_begin.get(),
            &cols,
            range.clone(),
            &mut self.rho,
            v.lanes,
        );
        let rho = &mut v.rho.get_mut()[range.clone()];
        rho.copy_from_slice(&self.rho);
        super::update_pressure(v.params, rho, &mut v.press.get_mut()[range]);
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::FilterGpu::new(&g.ctx));
        kernel.dispatch(g, v.len);
        Ok(())
    }
}
