use sluice_engine::gpu::{GpuColumns, Kernel};
use sluice_engine::{StepError, System, View};

/// The no-penetration correction of mDBC (DualSPHysics 5.4's mDBC2 `NoPenetration`,
/// read from its source: PHYSICS.md's mDBC has no such term, so this is an addition to
/// it, off unless a scene asks): for every fluid particle closing on the first layer of a
/// wall, the velocity change per axis that reflects its motion towards the wall, which
/// the step's update (`integrate`, or Symplectic's `correct`) applies. Only with
/// `physics.no_penetration`, after the sweep whose velocities the update advances.
///
/// Why it is there: mDBC's walls push back on fluid only through pressure, and a
/// particle of a thin film in tension (negative pressure, which the wall particles,
/// reading rho0 from a sparse ghost, do not share) is pulled into the wall and stays
/// inside it (docs/validation.md, "Fluid inside mDBC walls").
#[derive(Default)]
pub struct Deflect {
    gpu: Option<Kernel>,
}

impl System for Deflect {
    sluice_engine::declared!("deflect", Pi,
        reads [Position, Velocity, GhostOffset, CellKey, CellBegin],
        writes [Deflection], gpu);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let fluid = v.fluid_range();
        let walls = super::Walls {
            p: v.params,
            grid: v.grid,
            cell_begin: v.cell_begin.get(),
            pos: v.pos.get(),
            vel: v.vel.get(),
            ghost: v.ghost.get(),
        };
        let out = &mut v.deflection.get_mut()[fluid.clone()];
        super::deflect(&walls, &v.key.get()[fluid.clone()], fluid.start, out);
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| super::kernel(&g.ctx));
        kernel.dispatch_over(g, v.len as u32, |_| None);
        Ok(())
    }
}
