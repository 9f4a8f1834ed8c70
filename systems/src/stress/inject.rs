//! A NaN written into one particle between two steps, through `Simulation::host_mut`:
//! the column is brought to the host and marked written there, so the next GPU stage
//! uploads the NaN instead of trusting its own copy.

use sluice_engine::driver::{Observer, RunError};
use sluice_engine::{Field, Kind, Simulation};

use super::manifest::{InjectedField, Injection};

impl InjectedField {
    pub fn field(self) -> Field {
        match self {
            InjectedField::Position => Field::Position,
            InjectedField::Velocity => Field::Velocity,
            InjectedField::Density => Field::Density,
        }
    }
}

/// Where an injection was done: what the diagnosis must name.
#[derive(Clone, Copy, Debug)]
pub struct Injected {
    pub step: u64,
    pub id: u32,
    pub field: InjectedField,
    /// Simulated time at the start of the step.
    pub time: f64,
}

/// Where an injection stands.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Status {
    #[default]
    Pending,
    Done,
    /// The particle was gone (excluded) when its step came.
    NotLive,
}

/// Writes NaN into the first component of `field` of particle `id` (not a boundary or
/// excluded one), so that it holds NaN when step `step` begins.
pub struct Injector {
    pub injection: Injection,
    pub id: u32,
    pub status: Status,
    /// Set when step `step` begins.
    pub injected: Option<Injected>,
}

impl Injector {
    fn apply(&mut self, sim: &mut Simulation) {
        let field = self.injection.field;
        sim.sync();
        let s = sim.host_mut(&[field.field()]);
        let p = &mut s.particles;
        let found = (0..p.len()).find(|&i| p.id[i] == self.id && p.kind[i] == Kind::FLUID);
        self.status = match found {
            Some(i) => {
                match field {
                    InjectedField::Position => p.pos[i].x = f32::NAN,
                    InjectedField::Velocity => p.vel[i].x = f32::NAN,
                    InjectedField::Density => p.rho[i] = f32::NAN,
                }
                Status::Done
            }
            None => Status::NotLive,
        };
    }
}

impl Observer for Injector {
    /// Step 0 has no step before it: its injection goes in before the run.
    fn start(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        if self.injection.step == 0 {
            self.apply(sim);
        }
        Ok(())
    }

    fn before_step(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        if sim.state.step == self.injection.step {
            self.injected = Some(Injected {
                step: sim.state.step,
                id: self.id,
                field: self.injection.field,
                time: sim.state.time,
            });
        }
        Ok(())
    }

    /// Right after the step before the target, before anything samples or writes it.
    fn after_step(&mut self, sim: &mut Simulation, _began: f64) -> Result<(), RunError> {
        if sim.state.step == self.injection.step && self.status == Status::Pending {
            self.apply(sim);
        }
        Ok(())
    }
}
