use sluice_engine::gpu::{GpuColumns, Kernel};
use sluice_engine::{StepError, System, View};

/// Modified dynamic boundary condition (mDBC): before the step's interactions, each
/// boundary particle with a ghost offset takes the density the fluid has at its ghost
/// node across the wall, carried back to it by the hydrostatic step, and its pressure
/// from the EOS. Only with `physics.boundary: Modified`.
///
/// `confine` still runs after it (as DualSPHysics integrates the boundary's continuity
/// between corrections): with Verlet its rate only reaches the density this system
/// overwrites at the next step, so it changes no result, but its part of `visc_max`
/// keeps the dt rule the 2011 scheme's, and particles with no ghost stay dynamic.
#[derive(Default)]
pub struct Mirror {
    gpu: Option<Kernel>,
}

impl System for Mirror {
    sluice_engine::declared!("mirror", Pi, reads [Position, Density, GhostOffset, CellBegin],
        writes [Density, Pressure], gpu);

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
        super::mirror(
            &fluid,
            v.ghost.get(),
            bound_rho,
            &mut v.press.get_mut()[..nb],
        );
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| super::kernel(&g.ctx));
        kernel.dispatch_over(g, v.len as u32, |_| None);
        Ok(())
    }
}
