use sluice_engine::gpu::{GpuColumns, Kernel};
use sluice_engine::{Exclusion, Field, Finish, Kind, StepError, System, View};

/// Exclusion of fluid particles that left the domain, left the density range or went
/// non-finite: marked here, dropped by the next reorder, and every one logged.
#[derive(Default)]
pub struct Exclude {
    gpu: Option<Kernel>,
}

impl System for Exclude {
    sluice_engine::declared!("exclude", Su,
        reads [Position, Velocity, Density, CellBegin, Id, TimeStep], writes [Kind, Exclusions],
        gpu);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let (fluid, boundary) = (v.fluid_range(), v.boundary_range());
        let time = v.time + *v.dt.get() as f64;
        let (rho, id) = (v.rho.get(), v.id.get());
        if let Some(i) = boundary.clone().find(|&i| !rho[i].is_finite()) {
            return Err(StepError::NonFinite {
                step: v.step,
                time,
                id: id[i],
                kind: "boundary",
                field: Field::Density,
                value: rho[i].to_string(),
            });
        }
        let found = super::exclude(
            v.params,
            &v.pos.get()[fluid.clone()],
            &v.vel.get()[fluid.clone()],
            &rho[fluid.clone()],
        );
        let (kind, exclusions) = (v.kind.get_mut(), v.exclusions.get_mut());
        for (i, reason) in found {
            let i = fluid.start + i;
            kind[i] = Kind::EXCLUDED;
            exclusions.push(Exclusion {
                id: id[i],
                step: v.step,
                time,
                reason,
            });
        }
        let limit = v.max_excluded_fraction;
        if exclusions.len() as f64 > limit * v.fluid_initial as f64 {
            let last = exclusions.last().expect("over a limit >= 0 means some");
            return Err(StepError::TooManyExcluded {
                step: v.step,
                time,
                excluded: exclusions.len(),
                fluid: v.fluid_initial,
                limit,
                last_id: last.id,
                last_reason: last.reason.to_string(),
            });
        }
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| super::kernel(&g.ctx));
        kernel.dispatch_over(g, v.len as u32, |_| None);
        Ok(())
    }

    /// Exclusions are rare: only a step whose counters report one brings the columns
    /// back, and the CPU's pass (which finds the same particles, already marked on the
    /// GPU) logs them and applies the limit (`finish_on_host`).
    fn finish_gpu(&mut self, _: &mut View, g: &GpuColumns) -> Result<Finish, StepError> {
        Ok(if g.last.excluded == 0 && g.last.bad_boundary == 0 {
            Finish::Done
        } else {
            Finish::OnHost
        })
    }
}
