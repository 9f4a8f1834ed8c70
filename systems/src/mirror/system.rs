use sluice_engine::gpu::{GpuColumns, Kernel};
use sluice_engine::{StepError, System, View};

/// Modified dynamic boundary condition (mDBC): before the step's interactions, each
/// boundary particle with a ghost offset takes the density the fluid has at its ghost
/// node across the wall, carried back to it by the hydrostatic step, and its pressure
/// from the EOS. Only with `physics.boundary: Modified`.
///
/// It also sets those particles' density rate to 0: `confine` leaves an mDBC pipeline
/// (`assemble` says why; DualSPHysics keeps integrating the boundary's continuity
/// between corrections), unless some boundary particle has no ghost and so stays a
/// dynamic one, whose continuity `confine` then runs for every wall.
#[derive(Default)]
pub struct Mirror {
    gpu: Option<Kernel>,
}

impl System for Mirror {
    sluice_engine::declared!("mirror", Pi, reads [Position, Density, GhostOffset, CellBegin],
        writes [Density, Pressure, DensityRate], gpu);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let nb = v.boundary_range().end;
        let (bound_rho, fluid_rho) = v.rho.get_mut().split_at_mut(nb);
        let fluid = super::Fluid {
            p: v.params,
            grid: v.grid,
            cell_begin: v.cell_begin.get(),
            pos: v.pos.get(),
            rho: fluid_rho,
            first_fluid: nb,
        };
        let bound = super::Bound {
            rho: bound_rho,
            press: &mut v.press.get_mut()[..nb],
            drho: &mut v.drho.get_mut()[..nb],
        };
        super::mirror(&fluid, v.ghost.get(), bound, v.lanes);
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| super::kernel(&g.ctx));
        kernel.dispatch_over(g, v.len as u32, |_| None);
        Ok(())
    }
}
