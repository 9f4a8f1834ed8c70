use sluice_engine::gpu::{GpuColumns, Kernel};
use sluice_engine::{StepError, System, View};

use super::{Densities, Fluid};

/// Symplectic's predictor (PHYSICS.md, "Symplectic position-Verlet"): from the rates of
/// state n, fluid particles to r, v, rho at n+1/2 and boundary particles' densities,
/// saving state n for the corrector. Boundary particles do not move.
#[derive(Default)]
pub struct Predict {
    gpu: Option<Kernel>,
}

impl System for Predict {
    // State n goes to `pos_prev`, `vel_prev`, `rho_prev`: the corrector of the same step
    // reads it, before any sort, so no reorder need keep it.
    sluice_engine::declared!("predict", Su, reads [Acceleration, DensityRate, TimeStep, CellBegin],
        writes [Position, Velocity, Density, Pressure, PositionPrev, VelocityPrev, DensityPrev],
        gpu);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let (fluid, boundary) = (v.fluid_range(), v.boundary_range());
        let dt = *v.dt.get();
        super::predict_motion(
            dt,
            Fluid {
                pos: &mut v.pos.get_mut()[fluid.clone()],
                vel: &mut v.vel.get_mut()[fluid.clone()],
                pos_prev: &mut v.pos_prev.get_mut()[fluid.clone()],
                vel_prev: &mut v.vel_prev.get_mut()[fluid.clone()],
                acc: &v.acc.get()[fluid.clone()],
            },
        );
        for (range, floor) in [(fluid, None), (boundary, Some(v.params.rho0))] {
            super::predict_densities(
                v.params,
                dt,
                floor,
                Densities {
                    rho: &mut v.rho.get_mut()[range.clone()],
                    rho_prev: &mut v.rho_prev.get_mut()[range.clone()],
                    press: &mut v.press.get_mut()[range.clone()],
                    drho: &v.drho.get()[range],
                },
            );
        }
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| super::kernel(&g.ctx));
        kernel.dispatch_over(g, v.len as u32, |_| None);
        Ok(())
    }
}
