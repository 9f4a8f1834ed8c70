use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, Kind, SimState, StepError, System, SystemInfo, system_span};

use super::{BINDINGS, ReduceGpu};

/// dt reduction: the variable time step from the maxima of this step (eqs. of
/// Monaghan & Kos 1999 in PHYSICS.md), clamped below by `dt_min`.
#[derive(Default)]
pub struct Reduce {
    gpu: Option<ReduceGpu>,
    /// `run.max_clamped_steps`: enforced here, where a clamp is known to have happened,
    /// on the CPU and after a GPU step alike.
    max_clamped: Option<u64>,
}

impl Reduce {
    /// With the scene's limit on clamped steps (None: no limit).
    pub fn with_clamp_limit(max_clamped: Option<u64>) -> Reduce {
        Reduce {
            gpu: None,
            max_clamped,
        }
    }

    /// Fails once more steps have been clamped than the scene allows; `unclamped` gives
    /// the dt the scheme asked for at this step, for the message.
    fn enforce(&self, s: &SimState, unclamped: impl FnOnce() -> f32) -> Result<(), StepError> {
        match self.max_clamped {
            Some(limit) if s.stats.clamped_steps > limit => Err(StepError::TooManyClamped {
                step: s.step,
                time: s.time,
                dt: unclamped(),
                dt_min: s.params.dt_min,
                clamped: s.stats.clamped_steps,
                limit,
            }),
            _ => Ok(()),
        }
    }
}

static INFO: SystemInfo = SystemInfo {
    name: "reduce",
    category: Category::Su,
    reads: &[
        Field::Acceleration,
        Field::Velocity,
        Field::Density,
        Field::ViscMax,
        Field::CellBegin,
        Field::Id,
        Field::Kind,
    ],
    writes: &[Field::TimeStep],
};

impl System for Reduce {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("reduce", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let fluid = s.fluid_range();
        let all = 0..fluid.end;
        let p = &s.particles;
        let m = super::maxima(
            &p.acc[fluid.clone()],
            &p.vel[fluid.clone()],
            &p.visc_max[all],
        );
        if !m.is_finite() {
            // Name the particle at fault, which is what a user can act on: a non-finite
            // state (velocity, density) is the source, and its neighbours' accelerations
            // only caught it within the step; look for it first.
            let (i, field, value) = fluid
                .clone()
                .find_map(|i| {
                    if !p.vel[i].is_finite() {
                        Some((i, Field::Velocity, format!("{}", p.vel[i])))
                    } else if !p.rho[i].is_finite() {
                        Some((i, Field::Density, format!("{}", p.rho[i])))
                    } else {
                        None
                    }
                })
                .or_else(|| {
                    fluid
                        .clone()
                        .find(|&i| !p.acc[i].is_finite())
                        .map(|i| (i, Field::Acceleration, format!("{}", p.acc[i])))
                })
                .or_else(|| {
                    (0..fluid.end)
                        .find(|&i| !p.visc_max[i].is_finite())
                        .map(|i| (i, Field::ViscMax, format!("{}", p.visc_max[i])))
                })
                .unwrap_or((fluid.start, Field::TimeStep, "?".into()));
            return Err(StepError::NonFinite {
                step: s.step,
                time: s.time,
                id: p.id[i],
                kind: if p.kind[i] == Kind::BOUNDARY {
                    "boundary"
                } else {
                    "fluid"
                },
                field,
                value,
            });
        }
        let dt = super::time_step(&s.params, &m);
        if !dt.is_finite() || dt <= 0.0 {
            return Err(StepError::NonFiniteDt {
                step: s.step,
                time: s.time,
                dt,
                max_acc: m.acc,
                max_vel: m.vel,
                max_visc: m.visc,
            });
        }
        let clamped = dt < s.params.dt_min;
        record(s, if clamped { s.params.dt_min } else { dt }, clamped);
        self.enforce(s, || dt)
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self.gpu.get_or_insert_with(|| ReduceGpu::new(&g.ctx));
        kernel.dispatch(&g.ctx, s.particles.len(), g.columns_for(BINDINGS));
        Ok(())
    }

    /// dt is back on the host (`GpuColumns::finish_step`). A NaN means a maximum was not
    /// finite: the columns come back and the CPU's search names the particle.
    fn finish_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let dt = s.dt;
        if dt.is_finite() && dt > 0.0 {
            // The shader clamps; a dt equal to a positive dt_min was clamped (or landed
            // on it exactly, which the count then includes).
            let clamped = s.params.dt_min > 0.0 && dt == s.params.dt_min;
            record(s, dt, clamped);
            let kernel = self.gpu.as_ref().expect("finish_gpu follows run_gpu");
            return self.enforce(s, || kernel.unclamped_dt(&g.ctx, &s.params));
        }
        for &f in INFO.reads {
            g.to_host(s, f);
        }
        self.run_cpu(s)?;
        Err(StepError::NonFiniteDt {
            step: s.step,
            time: s.time,
            dt,
            max_acc: f32::NAN,
            max_vel: f32::NAN,
            max_visc: f32::NAN,
        })
    }
}

/// The step's dt and the run's statistics of it.
fn record(s: &mut SimState, dt: f32, clamped: bool) {
    if clamped {
        s.stats.clamped_steps += 1;
    }
    s.stats.dt_min = s.stats.dt_min.min(dt);
    s.stats.dt_max = s.stats.dt_max.max(dt);
    s.dt = dt;
}
