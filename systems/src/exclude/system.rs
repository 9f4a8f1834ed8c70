use sluice_engine::{
    Category, Exclusion, Field, Kind, SimState, StepError, System, SystemInfo, system_span,
};

/// Exclusion of fluid particles that left the domain, left the density range or went
/// non-finite: marked here, dropped by the next reorder, and every one logged.
pub struct Exclude;

static INFO: SystemInfo = SystemInfo {
    name: "exclude",
    category: Category::Su,
    reads: &[Field::Position, Field::Velocity, Field::Density],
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
}
