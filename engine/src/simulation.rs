//! A scene's state and its pipeline, stepped together.

use crate::error::StepError;
use crate::field::Field;
use crate::pipeline::Pipeline;
use crate::state::SimState;

pub struct Simulation {
    pub state: SimState,
    pub pipeline: Pipeline,
}

impl Simulation {
    /// One step inside the `step` span, whose time the profiler takes as the step's.
    pub fn step(&mut self) -> Result<(), StepError> {
        let _span = tracing::info_span!("step", step = self.state.step).entered();
        self.pipeline.run(&mut self.state)?;
        self.state.advance();
        Ok(())
    }

    /// Makes the host's particle columns current (after GPU stages).
    pub fn sync(&mut self) {
        self.pipeline.sync(&mut self.state);
    }

    /// The fault the GPU reported, if it has (what `sync` brought back is then not to
    /// be written anywhere).
    pub fn device_fault(&self) -> Option<StepError> {
        self.pipeline.device_fault(&self.state)
    }

    /// The state, for a change from outside the step to `fields` (see
    /// `Pipeline::host_mut`).
    pub fn host_mut(&mut self, fields: &[Field]) -> &mut SimState {
        self.pipeline.host_mut(&mut self.state, fields)
    }

    /// Steps until the simulated time reaches `t_end`.
    pub fn run_until(&mut self, t_end: f64) -> Result<(), StepError> {
        while self.state.time < t_end {
            self.step()?;
        }
        Ok(())
    }
}
