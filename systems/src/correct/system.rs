use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

use super::{CorrectGpu, Densities, Fluid};

/// Symplectic's corrector (PHYSICS.md, "Symplectic position-Verlet"): from the rates at
/// n+1/2 and the state n the predictor saved, fluid particles to r, v, rho at n+1 and
/// boundary particles' densities.
pub struct Correct {
    /// Move with the XSPH velocity (`interact` sums it at the half step).
    xsph: bool,
    /// Apply `deflect`'s no-penetration correction.
    deflection: bool,
    info: SystemInfo,
    gpu: Option<CorrectGpu>,
}

impl Correct {
    pub fn new(xsph: bool) -> Correct {
        let info = declare!("correct", Su,
            reads [Acceleration, DensityRate, TimeStep, CellBegin, PositionPrev, VelocityPrev,
                DensityPrev],
            writes [Position, Velocity, Density, Pressure], gpu)
        .reads_if(xsph, &[Field::MoveVelocity]);
        Correct {
            xsph,
            deflection: false,
            info,
            gpu: None,
        }
    }

    /// The same, applying the no-penetration correction `deflect` wrote.
    pub fn with_deflection(mut self, on: bool) -> Correct {
        self.info = self.info.reads_if(on, &[Field::Deflection]);
        self.deflection = on;
        self
    }
}

impl System for Correct {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let (fluid, boundary) = (v.fluid_range(), v.boundary_range());
        let dt = *v.dt.get();
        let vel_move: &[glam::Vec3] = if self.xsph {
            &v.vel_move.get()[fluid.clone()]
        } else {
            &[]
        };
        let deflection: &[glam::Vec3] = if self.deflection {
            &v.deflection.get()[fluid.clone()]
        } else {
            &[]
        };
        super::correct_motion(
            dt,
            Fluid {
                pos: &mut v.pos.get_mut()[fluid.clone()],
                vel: &mut v.vel.get_mut()[fluid.clone()],
                pos_prev: &v.pos_prev.get()[fluid.clone()],
                vel_prev: &v.vel_prev.get()[fluid.clone()],
                acc: &v.acc.get()[fluid.clone()],
                vel_move,
                deflection,
            },
        );
        for (range, floor) in [(fluid, None), (boundary, Some(v.params.rho0))] {
            super::correct_densities(
                v.params,
                dt,
                floor,
                Densities {
                    rho: &mut v.rho.get_mut()[range.clone()],
                    rho_prev: &v.rho_prev.get()[range.clone()],
                    press: &mut v.press.get_mut()[range.clone()],
                    drho: &v.drho.get()[range],
                },
            );
        }
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| CorrectGpu::new(&g.ctx));
        kernel.dispatch(g, v.len, self.xsph, self.deflection);
        Ok(())
    }
}
