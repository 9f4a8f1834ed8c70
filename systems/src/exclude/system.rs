use sluice_engine::gpu::GpuColumns;
use sluice_engine::{
    Category, Exclusion, Field, Kind, SimState, StepError, System, SystemInfo, system_span,
};

use super::{BINDINGS, ExcludeGpu};

/// Exclusion of fluid particles that left the domain, left the density range or went
/// non-finite: marked here, dropped by the next reorder, and every one logged.
#[derive(Default)]
pub struct Exclude {
    gpu: Option<ExcludeGpu>,
}

static INFO: SystemInfo = SystemInfo {
    name: "exclude",
    category: Category::Su,
    reads: &[
        Field::Position,
        Field::Velocity,
        Field::Density,
        Field::CellBegin,
        Field::Id,
    ],
    writes: &[Field::Kind],
};

impl System for Exclude {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("exclude", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let (fluid, boundary) = (s.fluid_range(), s.boundary_range());
        let p = &mut s.particles;
        let time = s.time + s.dt as f64;
        if let Some(i) = boundary.clone().find(|&i| !p.rho[i].is_finite()) {
            return Err(StepError::NonFinite {
                step: s.step,
                time,
                id: p.id[i],
                kind: "boundary",
                field: Field::Density,
                value: p.rho[i].to_string(),
            });
        }
        let found = super::exclude(
            &s.params,
            &p.pos[fluid.clone()],
            &p.vel[fluid.clone()],
            &p.rho[fluid.clone()],
        );
        for (i, reason) in found {
            let i = fluid.start + i;
            p.kind[i] = Kind::EXCLUDED;
            s.exclusions.push(Exclusion {
                id: p.id[i],
                step: s.step,
                time,
                reason,
            });
        }
        let limit = s.max_excluded_fraction;
        if s.exclusions.len() as f64 > limit * s.fluid_initial as f64 {
            let last = s.exclusions.last().expect("over a limit >= 0 means some");
            return Err(StepError::TooManyExcluded {
                step: s.step,
                time,
                excluded: s.exclusions.len(),
                fluid: s.fluid_initial,
                limit,
                last_id: last.id,
                last_reason: last.reason.to_string(),
            });
        }
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| ExcludeGpu::new(&g.ctx));
        let columns = g.columns_for(BINDINGS);
        kernel.dispatch(&g.ctx, s.particles.len(), columns, g.counters());
        Ok(())
    }

    /// Exclusions are rare: only a step whose counters report one brings the columns
    /// back, and the CPU's pass (which finds the same particles, already marked on the
    /// GPU) logs them and applies the limit.
    fn finish_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        if g.last.excluded == 0 && g.last.bad_boundary == 0 {
            return Ok(());
        }
        for &f in INFO.reads.iter().chain(INFO.writes) {
            g.to_host(s, f);
        }
        self.run_cpu(s)
    }
}
