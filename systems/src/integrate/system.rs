use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

use super::{BINDINGS, Columns, IntegrateGpu};

/// Verlet update (an Euler step every N_s steps): positions, velocities and densities
/// of fluid particles, densities of boundary particles.
pub struct Integrate {
    /// Move with the XSPH velocity (`interact` sums it).
    pub xsph: bool,
    gpu: Option<IntegrateGpu>,
}

impl Integrate {
    pub fn new(xsph: bool) -> Integrate {
        Integrate { xsph, gpu: None }
    }
}

const WRITES: &[Field] = &[
    Field::Position,
    Field::Velocity,
    Field::VelocityPrev,
    Field::Density,
    Field::DensityPrev,
    Field::Pressure,
];

static INFO: SystemInfo = SystemInfo {
    name: "integrate",
    category: Category::Su,
    reads: &[
        Field::Acceleration,
        Field::DensityRate,
        Field::TimeStep,
        Field::Velocity,
        Field::Density,
        Field::CellBegin,
    ],
    writes: WRITES,
};

static INFO_XSPH: SystemInfo = SystemInfo {
    name: "integrate",
    category: Category::Su,
    reads: &[
        Field::Acceleration,
        Field::DensityRate,
        Field::TimeStep,
        Field::Velocity,
        Field::Density,
        Field::CellBegin,
        Field::MoveVelocity,
    ],
    writes: WRITES,
};

impl System for Integrate {
    fn info(&self) -> &'static SystemInfo {
        if self.xsph { &INFO_XSPH } else { &INFO }
    }

    fn span(&self) -> tracing::Span {
        system_span!("integrate", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let euler = s.is_euler_step();
        let (fluid, boundary) = (s.fluid_range(), s.boundary_range());
        let p = &mut s.particles;
        let move_vel = if self.xsph {
            &p.vel_move[fluid.clone()]
        } else {
            &p.vel[fluid.clone()]
        };
        super::advance_positions(
            s.dt,
            &mut p.pos[fluid.clone()],
            move_vel,
            &p.acc[fluid.clone()],
        );
        super::advance_velocities(
            s.dt,
            euler,
            &mut p.vel[fluid.clone()],
            &mut p.vel_prev[fluid.clone()],
            &p.acc[fluid.clone()],
        );
        for (range, floor) in [(fluid, None), (boundary, Some(s.params.rho0))] {
            super::advance_densities(
                &s.params,
                s.dt,
                euler,
                floor,
                Columns {
                    rho: &mut p.rho[range.clone()],
                    rho_prev: &mut p.rho_prev[range.clone()],
                    press: &mut p.press[range.clone()],
                    drho: &p.drho[range],
                },
            );
        }
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| IntegrateGpu::new(&g.ctx));
        let columns = g.columns_where(BINDINGS, |f| f != Field::MoveVelocity || self.xsph);
        kernel.dispatch(&g.ctx, s.particles.len(), s.is_euler_step(), columns);
        Ok(())
    }
}
