//! The executor: an ordered list of (system, backend) stages.
//!
//! The executor, not the system, opens the tracing span around each run, so every system
//! is timed the same way and a profiler sees the step as the list it is.

use std::fmt;

use crate::access::{Use, View};
use crate::driver::Clock;
use crate::error::StepError;
use crate::field::{Field, PARTICLE_STATE};
use crate::gpu::GpuColumns;
use crate::state::SimState;
use crate::system::{Finish, Schedule, System, SystemInfo};

/// Where a stage runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Backend {
    Cpu,
    Gpu,
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        })
    }
}

pub struct Stage {
    pub system: Box<dyn System>,
    pub backend: Backend,
    /// Simulated time of the next run, for `Schedule::Period`.
    next_due: f64,
    /// How the system used each field over its CPU runs so far.
    uses: Vec<(Field, Use)>,
}

impl Stage {
    /// Simulated time of the next run of a `Schedule::Period` stage: part of a
    /// checkpoint, since it depends on when the stage last ran.
    pub fn next_due(&self) -> f64 {
        self.next_due
    }

    pub fn set_next_due(&mut self, t: f64) {
        self.next_due = t;
    }

    /// How the system used each field over its CPU runs so far: every field it declares
    /// should show up here, read or written as declared.
    pub fn uses(&self) -> &[(Field, Use)] {
        &self.uses
    }

    /// Runs the CPU twin on its view, and notes how it used each field.
    fn run_cpu(&mut self, state: &mut SimState) -> Result<(), StepError> {
        let mut view = View::new(self.system.info(), state);
        let result = self.system.run_cpu(&mut view);
        let uses = view.uses();
        apply_live(view.live_count(), state);
        if self.uses.is_empty() {
            self.uses = uses;
        } else {
            for ((_, total), (_, this)) in self.uses.iter_mut().zip(uses) {
                total.read |= this.read;
                total.written |= this.written;
            }
        }
        result
    }

    /// Whether the stage runs this step (and, if so, when it runs next).
    fn is_due(&mut self, step: u64, time: f64) -> bool {
        match self.system.schedule() {
            Schedule::EveryStep => true,
            Schedule::Every(n) => step > 0 && step.is_multiple_of(n as u64),
            Schedule::Period(period) => {
                let mut clock = Clock::resume(period, self.next_due);
                let due = clock.tick(time);
                self.next_due = clock.next();
                due
            }
        }
    }
}

#[derive(Default)]
pub struct Pipeline {
    stages: Vec<Stage>,
    gpu: Option<GpuColumns>,
}

/// Fields that persist from step to step besides the particle columns
/// (`PARTICLE_STATE`); any other field must be written by an earlier stage of the same
/// step before a stage reads it.
const PERSISTENT_SCALARS: &[Field] = &[
    Field::TimeStepNext,
    Field::Pairs,
    Field::Stats,
    Field::Exclusions,
    Field::Gauges,
];

impl Pipeline {
    pub fn push(&mut self, system: impl System + 'static, backend: Backend) {
        self.stages.push(Stage {
            system: Box::new(system),
            backend,
            next_due: 0.0,
            uses: Vec::new(),
        });
    }

    pub fn stages(&self) -> &[Stage] {
        &self.stages
    }

    pub fn stages_mut(&mut self) -> &mut [Stage] {
        &mut self.stages
    }

    /// Whether any stage runs on the GPU.
    pub fn needs_gpu(&self) -> bool {
        self.stages.iter().any(|s| s.backend == Backend::Gpu)
    }

    pub fn gpu(&self) -> Option<&GpuColumns> {
        self.gpu.as_ref()
    }

    pub fn set_gpu(&mut self, gpu: GpuColumns) {
        self.gpu = Some(gpu);
    }

    /// Brings every column whose only current copy is on the GPU back to the host, and
    /// what the GPU twins hold back for it (for output, or the end of a run).
    pub fn sync(&mut self, state: &mut SimState) {
        if let Some(gpu) = &mut self.gpu {
            gpu.sync(state);
            let on_gpu: Vec<usize> = (0..self.stages.len())
                .filter(|&i| self.stages[i].backend == Backend::Gpu)
                .collect();
            self.flush(&on_gpu, state);
        }
    }

    /// Has the GPU stages `stages` hand the host what their twins still hold back.
    fn flush(&mut self, stages: &[usize], state: &mut SimState) {
        let gpu = self.gpu.as_mut().expect("only GPU stages flush");
        for &index in stages {
            let system = &mut self.stages[index].system;
            let mut view = View::new(system.info(), state);
            gpu.enter(system.info());
            system.flush_gpu(&mut view, gpu);
            gpu.leave();
        }
    }

    /// Checks that every stage reads only what persists or what an earlier stage wrote.
    pub fn check_order(&self) -> Result<(), String> {
        let mut written: Vec<Field> = [PARTICLE_STATE, PERSISTENT_SCALARS].concat();
        for stage in &self.stages {
            let info = stage.system.info();
            if let Some(f) = info.reads.iter().find(|f| !written.contains(f)) {
                return Err(format!(
                    "system `{}` reads `{f}` before any earlier system writes it",
                    info.name
                ));
            }
            written.extend_from_slice(&info.writes);
        }
        Ok(())
    }

    pub fn contains(&self, name: &str) -> bool {
        self.stages.iter().any(|s| s.system.info().name == name)
    }

    /// The fault the GPU reported, as the error of the step at `state`'s clock.
    pub fn device_fault(&self, state: &SimState) -> Option<StepError> {
        let message = self.gpu.as_ref()?.ctx.fault()?;
        Some(StepError::Device {
            step: state.step,
            time: state.time,
            message,
        })
    }

    /// Runs one step's stages in order (the clock is advanced by the caller). A fault
    /// of the GPU under the step is its error, before any other the step's systems met
    /// (reading the zeros a lost device gives).
    pub fn run(&mut self, state: &mut SimState) -> Result<(), StepError> {
        let ran = self.run_stages(state);
        match self.device_fault(state) {
            Some(fault) => Err(fault),
            None => ran,
        }
    }

    fn run_stages(&mut self, state: &mut SimState) -> Result<(), StepError> {
        let mut ran_gpu = Vec::new();
        for index in 0..self.stages.len() {
            if !self.stages[index].is_due(state.step, state.time) {
                continue;
            }
            self.settle_logs(index, &mut ran_gpu, state)?;
            let stage = &mut self.stages[index];
            let device = stage.backend == Backend::Gpu;
            // Writes are read-modify-write (a system may write part of a column), so
            // both what a stage reads and what it writes must be current on its side.
            if let Some(gpu) = &mut self.gpu {
                for &f in on_gpu(stage.system.info()) {
                    if device {
                        gpu.to_device(state, f);
                    } else {
                        gpu.to_host(state, f);
                    }
                }
            }
            {
                let span = stage.system.span();
                let _entered = span.enter();
                match stage.backend {
                    Backend::Cpu => stage.run_cpu(state)?,
                    Backend::Gpu => {
                        let gpu = self.gpu.as_mut().expect("a GPU stage has a GPU");
                        let n = state.particles.len() as u32;
                        if ran_gpu.is_empty() {
                            gpu.begin_step(&state.params, &state.grid.uniform(n));
                        } else {
                            // A stage before this one (a comm system's, on either
                            // side) changed the count.
                            gpu.ctx.set_grid(&state.grid.uniform(n));
                        }
                        ran_gpu.push(index);
                        let mut view = View::new(stage.system.info(), state);
                        gpu.enter(stage.system.info());
                        let ran = stage.system.run_gpu(&mut view, gpu);
                        gpu.leave();
                        ran?
                    }
                }
            }
            if let Some(gpu) = &mut self.gpu {
                for &f in written_on_gpu(stage.system.info()) {
                    gpu.wrote(f, device);
                }
            }
        }
        if let (Some(gpu), false) = (&mut self.gpu, ran_gpu.is_empty()) {
            gpu.finish_step(state);
            self.finish(&ran_gpu, state)?;
        }
        Ok(())
    }

    /// Runs the finish of the GPU stages `ran` after the step's counters came back.
    fn finish(&mut self, ran: &[usize], state: &mut SimState) -> Result<(), StepError> {
        let gpu = self.gpu.as_mut().expect("only GPU stages finish");
        for &index in ran {
            let system = &mut self.stages[index].system;
            let mut view = View::new(system.info(), state);
            gpu.enter(system.info());
            let finish = system.finish_gpu(&mut view, gpu);
            gpu.leave();
            if finish? == Finish::OnHost {
                for &f in on_gpu(system.info()) {
                    gpu.to_host(state, f);
                }
                run_on_host(system.as_mut(), state, |s, v| s.finish_on_host(v))?;
                for &f in written_on_gpu(system.info()) {
                    gpu.wrote(f, false);
                }
            }
        }
        Ok(())
    }

    /// A GPU twin appends to a host-side log late: its exclusions at its finish, once
    /// the counters say there are some; its gauge rows when a batch of them is full or
    /// the host syncs. A later stage that touches the log in the same step must find it
    /// whole: `migrate`, which forgets the halo's exclusions and then moves particles
    /// between ranks (and needs the columns as the exclusions were found in), and
    /// `collect`, which sums each new gauge row over the ranks. So before stage `next`
    /// runs, the earlier GPU stages of `ran` that write a log it touches are finished
    /// and flushed now, and leave `ran`; the counters keep counting, and the step's end
    /// reads them all.
    fn settle_logs(
        &mut self,
        next: usize,
        ran: &mut Vec<usize>,
        state: &mut SimState,
    ) -> Result<(), StepError> {
        const LOGS: [Field; 2] = [Field::Exclusions, Field::Gauges];
        let info = self.stages[next].system.info();
        let touched: Vec<Field> = (info.reads.iter().chain(&info.writes))
            .filter(|f| LOGS.contains(f))
            .copied()
            .collect();
        if touched.is_empty() {
            return Ok(());
        }
        let (writers, rest): (Vec<usize>, Vec<usize>) = ran.iter().partition(|&&i| {
            let writes = &self.stages[i].system.info().writes;
            touched.iter().any(|f| writes.contains(f))
        });
        if writers.is_empty() {
            return Ok(());
        }
        *ran = rest;
        self.gpu.as_mut().expect("GPU stages ran").settle();
        self.finish(&writers, state)?;
        self.flush(&writers, state);
        Ok(())
    }

    /// The host's state, with `fields` made current there and marked written there,
    /// for a change from outside the step (a fault injection): the next GPU stage then
    /// uploads the change instead of trusting its own, older copy.
    pub fn host_mut<'a>(&mut self, state: &'a mut SimState, fields: &[Field]) -> &'a mut SimState {
        if let Some(gpu) = &mut self.gpu {
            for &f in fields.iter().filter(|f| f.on_gpu()) {
                gpu.to_host(state, f);
                gpu.wrote(f, false);
            }
        }
        state
    }
}

/// The fields a system reads or writes that have a GPU copy to keep current.
fn on_gpu(info: &SystemInfo) -> impl Iterator<Item = &Field> {
    info.reads.iter().chain(&info.writes).filter(|f| f.on_gpu())
}

/// The fields a system writes that have a GPU copy.
fn written_on_gpu(info: &SystemInfo) -> impl Iterator<Item = &Field> {
    info.writes.iter().filter(|f| f.on_gpu())
}

/// Drops every particle past the live count a system set (`Field::Live`): every
/// column at once, so none is left longer than the others.
fn apply_live(live: Option<usize>, state: &mut SimState) {
    if let Some(n) = live {
        state.particles.truncate(n);
    }
}

/// Runs `run` (a CPU twin or its host finish) on the system's view of `s`, then applies
/// the live count it set.
fn run_on_host(
    system: &mut dyn System,
    s: &mut SimState,
    run: impl FnOnce(&mut dyn System, &mut View) -> Result<(), StepError>,
) -> Result<(), StepError> {
    let mut view = View::new(system.info(), s);
    let result = run(system, &mut view);
    apply_live(view.live_count(), s);
    result
}

/// Runs one system's CPU twin on `s` through its view, outside any pipeline: for tests
/// and tools that drive a system alone.
pub fn run_alone(system: &mut dyn System, s: &mut SimState) -> Result<(), StepError> {
    run_on_host(system, s, |system, v| system.run_cpu(v))
}
