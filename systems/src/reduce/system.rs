use sluice_engine::gpu::GpuColumns;
use sluice_engine::state::RunStats;
use sluice_engine::{Field, Finish, Kind, Params, StepError, System, SystemInfo, View, declare};

use super::ReduceGpu;

/// Which dt a reduction decides.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(u32)]
pub enum Role {
    /// Verlet: this step's dt, from this step's rates.
    #[default]
    Verlet,
    /// After Symplectic's first sweep: this step's dt is the one the last step decided
    /// (`dt_next`, h / c0 before the first step), and `dt_next` becomes the dt these
    /// rates (F^n) allow.
    Predictor,
    /// After Symplectic's second sweep: `dt_next` becomes the smaller of the predictor's
    /// and the one these rates (F^{n+1/2}) allow, as DualSPHysics' `ComputeStep_Sym`.
    Corrector,
}

/// dt reduction: the variable time step from the maxima of this step (eqs. of
/// Monaghan & Kos 1999 in PHYSICS.md), clamped below by `dt_min`.
pub struct Reduce {
    role: Role,
    info: SystemInfo,
    gpu: Option<ReduceGpu>,
    /// `run.max_clamped_steps`: enforced here, where a clamp is known to have happened,
    /// on the CPU and after a GPU step alike.
    max_clamped: Option<u64>,
}

impl Default for Reduce {
    fn default() -> Reduce {
        Reduce::with_clamp_limit(None)
    }
}

impl Reduce {
    /// With the scene's limit on clamped steps (None: no limit).
    pub fn with_clamp_limit(max_clamped: Option<u64>) -> Reduce {
        Reduce::symplectic(Role::Verlet, max_clamped)
    }

    /// One of Symplectic's two reductions (the clamp limit is enforced by the
    /// predictor's, which sets the step's dt), or Verlet's with `Role::Verlet`.
    pub fn symplectic(role: Role, max_clamped: Option<u64>) -> Reduce {
        let symplectic = role != Role::Verlet;
        let info = declare!("reduce", Su,
            reads [Acceleration, Velocity, Density, ViscMax, CellBegin, Id, Kind],
            writes [TimeStep], gpu)
        .reads_if(symplectic, &[Field::TimeStepNext])
        .writes_if(symplectic, &[Field::TimeStepNext])
        // The corrector writes dt only on the GPU, and only to stop the step (a NaN, as
        // `finish_gpu` reads it); on the CPU it returns the error instead. The
        // predictor's reduction counts the step.
        .writes_if(role != Role::Corrector, &[Field::Stats]);
        Reduce {
            role,
            info,
            gpu: None,
            max_clamped,
        }
    }

    /// Fails once more steps have been clamped than the scene allows; `unclamped` gives
    /// the dt the scheme asked for at this step (under the view's parameters), for the
    /// message.
    fn enforce(&self, v: &View, unclamped: impl FnOnce(&Params) -> f32) -> Result<(), StepError> {
        let clamped = v.stats.get().clamped_steps;
        match self.max_clamped {
            Some(limit) if clamped > limit => Err(StepError::TooManyClamped {
                step: v.step,
                time: v.time,
                dt: unclamped(v.params),
                dt_min: v.params.dt_min,
                clamped,
                limit,
            }),
            _ => Ok(()),
        }
    }
}

impl System for Reduce {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let fluid = v.fluid_range();
        let (acc, vel, visc_max) = (v.acc.get(), v.vel.get(), v.visc_max.get());
        // Over the fluid only: a pair with a boundary particle is some fluid particle's
        // pair, with the same |v_ab . r_ab|, so the largest is among the fluid's.
        let m = super::maxima(
            &acc[fluid.clone()],
            &vel[fluid.clone()],
            &visc_max[fluid.clone()],
        );
        if !m.is_finite() {
            let (rho, kind) = (v.rho.get(), v.kind.get());
            // Name the particle at fault, which is what a user can act on: a non-finite
            // state (velocity, density) is the source, and its neighbours' accelerations
            // only caught it within the step; look for it first.
            let (i, field, value) = fluid
                .clone()
                .find_map(|i| {
                    if !vel[i].is_finite() {
                        Some((i, Field::Velocity, format!("{}", vel[i])))
                    } else if !rho[i].is_finite() {
                        Some((i, Field::Density, format!("{}", rho[i])))
                    } else {
                        None
                    }
                })
                .or_else(|| {
                    fluid
                        .clone()
                        .find(|&i| !acc[i].is_finite())
                        .map(|i| (i, Field::Acceleration, format!("{}", acc[i])))
                })
                .or_else(|| {
                    fluid
                        .clone()
                        .find(|&i| !visc_max[i].is_finite())
                        .map(|i| (i, Field::ViscMax, format!("{}", visc_max[i])))
                })
                .unwrap_or((fluid.start, Field::TimeStep, "?".into()));
            return Err(StepError::NonFinite {
                step: v.step,
                time: v.time,
                id: v.id.get()[i],
                kind: if kind[i] == Kind::BOUNDARY {
                    "boundary"
                } else {
                    "fluid"
                },
                field,
                value,
            });
        }
        let dt = super::time_step(v.params, &m);
        if !dt.is_finite() || dt <= 0.0 {
            return Err(StepError::NonFiniteDt {
                step: v.step,
                time: v.time,
                dt,
                max_acc: m.acc,
                max_vel: m.vel,
                max_visc: m.visc,
            });
        }
        let dt = match self.role {
            Role::Verlet => dt,
            Role::Predictor => std::mem::replace(v.dt_next.get_mut(), dt),
            Role::Corrector => {
                let next = v.dt_next.get_mut();
                *next = next.min(dt);
                return Ok(());
            }
        };
        let clamped = dt < v.params.dt_min;
        let dt_min = v.params.dt_min;
        record(v, if clamped { dt_min } else { dt }, clamped);
        self.enforce(v, |_| dt)
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let role = self.role;
        let kernel = self.gpu.get_or_insert_with(|| ReduceGpu::new(&g.ctx, role));
        kernel.dispatch(g, v.len);
        Ok(())
    }

    /// dt is back on the host (`GpuColumns::finish_step`). A NaN means a maximum was not
    /// finite: the columns come back and the CPU's search names the particle
    /// (`finish_on_host`).
    fn finish_gpu(&mut self, v: &mut View, g: &GpuColumns) -> Result<Finish, StepError> {
        let dt = *v.dt.get();
        if !(dt.is_finite() && dt > 0.0) {
            return Ok(Finish::OnHost);
        }
        if self.role == Role::Corrector {
            return Ok(Finish::Done);
        }
        // The shader clamps; a dt equal to a positive dt_min was clamped (or landed on it
        // exactly, which the count then includes).
        let clamped = v.params.dt_min > 0.0 && dt == v.params.dt_min;
        record(v, dt, clamped);
        let kernel = self.gpu.as_ref().expect("finish_gpu follows run_gpu");
        self.enforce(v, |params| kernel.unclamped_dt(&g.ctx, params))?;
        Ok(Finish::Done)
    }

    fn finish_on_host(&mut self, v: &mut View) -> Result<(), StepError> {
        let dt = *v.dt.get();
        self.run_cpu(v)?;
        Err(StepError::NonFiniteDt {
            step: v.step,
            time: v.time,
            dt,
            max_acc: f32::NAN,
            max_vel: f32::NAN,
            max_visc: f32::NAN,
        })
    }
}

/// The step's dt and the run's statistics of it.
fn record(v: &mut View, dt: f32, clamped: bool) {
    let stats: &mut RunStats = v.stats.get_mut();
    if clamped {
        stats.clamped_steps += 1;
    }
    stats.dt_min = stats.dt_min.min(dt);
    stats.dt_max = stats.dt_max.max(dt);
    *v.dt.get_mut() = dt;
}
