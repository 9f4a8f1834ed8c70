//! A NaN written into one particle between two steps.
//!
//! It is a stage of its own, on the CPU, appended to the case's pipeline and run at the
//! end of the step before the target: the executor then brings the column to the host
//! first and marks it written there, so the next GPU stage uploads it. Writing into the
//! host columns from outside the pipeline would leave the GPU's copy, still marked
//! current, without the NaN.

use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

use sluice_engine::{
    Category, Field, Kind, Schedule, SimState, StepError, System, SystemInfo, View, system_span,
};

use super::manifest::InjectedField;

impl InjectedField {
    pub fn field(self) -> Field {
        match self {
            InjectedField::Position => Field::Position,
            InjectedField::Velocity => Field::Velocity,
            InjectedField::Density => Field::Density,
        }
    }

    fn info(self) -> &'static SystemInfo {
        const READS: &[Field] = &[Field::Id, Field::Kind];
        static POSITION: SystemInfo = SystemInfo {
            name: "inject",
            category: Category::Su,
            reads: READS,
            writes: &[Field::Position],
        };
        static VELOCITY: SystemInfo = SystemInfo {
            name: "inject",
            category: Category::Su,
            reads: READS,
            writes: &[Field::Velocity],
        };
        static DENSITY: SystemInfo = SystemInfo {
            name: "inject",
            category: Category::Su,
            reads: READS,
            writes: &[Field::Density],
        };
        match self {
            InjectedField::Position => &POSITION,
            InjectedField::Velocity => &VELOCITY,
            InjectedField::Density => &DENSITY,
        }
    }
}

/// Where an injection stands, shared between its stage and the runner: 0 (the
/// default) while pending, then `DONE` or `NOT_LIVE`.
#[derive(Clone, Default)]
pub struct Status(Arc<AtomicU8>);

const DONE: u8 = 1;
const NOT_LIVE: u8 = 2;

impl Status {
    pub fn done(&self) -> bool {
        self.0.load(Ordering::Relaxed) == DONE
    }

    /// Whether the particle was gone (excluded) when its step came.
    pub fn missed(&self) -> bool {
        self.0.load(Ordering::Relaxed) == NOT_LIVE
    }
}

/// Writes NaN into the first component of `field` of particle `id` (not a boundary or
/// excluded one), so that it holds NaN when step `step` begins.
pub struct Inject {
    pub step: u64,
    pub id: u32,
    pub field: InjectedField,
    pub status: Status,
}

impl Inject {
    /// Writes the NaN now, into the host's columns.
    pub fn apply(&self, s: &mut SimState) {
        self.apply_to(&mut View::new(self.field.info(), s));
    }

    fn apply_to(&self, v: &mut View) {
        let (id, kind) = (v.id.get(), v.kind.get());
        let found = (0..v.len).find(|&i| id[i] == self.id && kind[i] == Kind::FLUID);
        let state = match found {
            Some(i) => {
                match self.field {
                    InjectedField::Position => v.pos.get_mut()[i].x = f32::NAN,
                    InjectedField::Velocity => v.vel.get_mut()[i].x = f32::NAN,
                    InjectedField::Density => v.rho.get_mut()[i] = f32::NAN,
                }
                DONE
            }
            None => NOT_LIVE,
        };
        self.status.0.store(state, Ordering::Relaxed);
    }
}

impl System for Inject {
    fn info(&self) -> &'static SystemInfo {
        self.field.info()
    }

    fn span(&self) -> tracing::Span {
        system_span!("inject", Category::Su)
    }

    /// The step before the target (1 and up: step 0 is injected before the run starts,
    /// as there is no step before it).
    fn schedule(&self) -> Schedule {
        match u32::try_from(self.step.saturating_sub(1)) {
            Ok(n) if n >= 1 => Schedule::Every(n),
            _ => Schedule::EveryStep,
        }
    }

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        if v.step + 1 == self.step && !self.status.done() {
            self.apply_to(v);
        }
        Ok(())
    }
}
