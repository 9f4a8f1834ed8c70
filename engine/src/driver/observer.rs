//! The one step loop, and the observers that see a run through it: what a run emits
//! (snapshots, checkpoints, gauges, progress, samples) is an observer, so every
//! command steps a simulation the same way and differs only in what it watches.

use super::error::RunError;
use crate::error::StepError;
use crate::simulation::Simulation;

/// Something that watches a run; every hook may stop it with an error.
pub trait Observer {
    /// Before the first step of this process (after a restart's checkpoint is in).
    fn start(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        let _ = sim;
        Ok(())
    }

    /// Before each step: where a change from outside the step goes in
    /// (`Simulation::host_mut`).
    fn before_step(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        let _ = sim;
        Ok(())
    }

    /// After each step; `began` is the simulated time the step started at.
    fn after_step(&mut self, sim: &mut Simulation, began: f64) -> Result<(), RunError> {
        let _ = (sim, began);
        Ok(())
    }

    /// A step failed: the run stops with `error` after every observer has seen it.
    fn failed(&mut self, sim: &mut Simulation, error: &StepError) -> Result<(), RunError> {
        let _ = (sim, error);
        Ok(())
    }

    /// After every observer's `after_step`: whether the run should end here, as if at
    /// its end (`finish` follows).
    fn stop(&mut self, sim: &Simulation) -> bool {
        let _ = sim;
        false
    }

    /// The run reached its end; the host's columns are current.
    fn finish(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        let _ = sim;
        Ok(())
    }
}

/// Where a run ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stop {
    /// The first step that reaches this simulated time.
    Time(f64),
    /// This step count (absolute, as `SimState::step`).
    Step(u64),
}

impl Stop {
    /// Whether another step is to be taken.
    fn before(self, sim: &Simulation) -> bool {
        match self {
            Stop::Time(t) => sim.state.time < t,
            Stop::Step(n) => sim.state.step < n,
        }
    }
}

/// Steps `sim` until `stop`, showing every step to `observers` in order.
pub fn drive(
    sim: &mut Simulation,
    stop: Stop,
    observers: &mut [&mut dyn Observer],
) -> Result<(), RunError> {
    for o in observers.iter_mut() {
        o.start(sim)?;
    }
    while stop.before(sim) {
        for o in observers.iter_mut() {
            o.before_step(sim)?;
        }
        let began = sim.state.time;
        if let Err(e) = sim.step() {
            for o in observers.iter_mut() {
                o.failed(sim, &e)?;
            }
            return Err(e.into());
        }
        for o in observers.iter_mut() {
            o.after_step(sim, began)?;
        }
        let mut stop = false;
        for o in observers.iter_mut() {
            stop |= o.stop(sim);
        }
        if stop {
            break;
        }
    }
    sim.sync();
    for o in observers.iter_mut() {
        o.finish(sim)?;
    }
    Ok(())
}
