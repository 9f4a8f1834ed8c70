use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Field, StepError, System, SystemInfo, View, declare};

use super::{Columns, IntegrateGpu};

/// Verlet update (an Euler step every N_s steps): positions, velocities and densities
/// of fluid particles, densities of boundary particles.
pub struct Integrate {
    /// Move with the XSPH velocity (`interact` sums it).
    xsph: bool,
    /// Apply `deflect`'s no-penetration correction.
    deflection: bool,
    info: SystemInfo,
    gpu: Option<IntegrateGpu>,
}

impl Integrate {
    pub fn new(xsph: bool) -> Integrate {
        let info = declare!("integrate", Su,
            reads [Acceleration, DensityRate, TimeStep, Velocity, Density, CellBegin],
            writes [Position, Velocity, VelocityPrev, Density, DensityPrev, Pressure], gpu)
        .reads_if(xsph, &[Field::MoveVelocity]);
        Integrate {
            xsph,
            deflection: false,
            info,
            gpu: None,
        }
    }

    /// The same, applying the no-penetration correction `deflect` wrote.
    pub fn with_deflection(mut self, on: bool) -> Integrate {
        self.info = self.info.reads_if(on, &[Field::Deflection]);
        self.deflection = on;
        self
    }
}

impl System for Integrate {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let euler = v.is_euler_step();
        let (fluid, boundary) = (v.fluid_range(), v.boundary_range());
        let dt = *v.dt.get();
        let acc = &v.acc.get()[fluid.clone()];
        let vel = &v.vel.get()[fluid.clone()];
        let move_vel = if self.xsph {
            &v.vel_move.get()[fluid.clone()]
        } else {
            vel
        };
        let deflection: &[glam::Vec3] = if self.deflection {
            &v.deflection.get()[fluid.clone()]
        } else {
            &[]
        };
        let pos = &mut v.pos.get_mut()[fluid.clone()];
        super::advance_positions(dt, pos, (move_vel, vel), acc, deflection);
        super::advance_velocities(
            dt,
            euler,
            &mut v.vel.get_mut()[fluid.clone()],
            &mut v.vel_prev.get_mut()[fluid.clone()],
            acc,
            deflection,
        );
        for (range, floor) in [(fluid, None), (boundary, Some(v.params.rho0))] {
            super::advance_densities(
                v.params,
                dt,
                euler,
                floor,
                Columns {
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
        let kernel = self.gpu.get_or_insert_with(|| IntegrateGpu::new(&g.ctx));
        kernel.dispatch(g, v.len, v.is_euler_step(), self.xsph, self.deflection);
        Ok(())
    }
}
