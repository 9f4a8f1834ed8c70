//! The executor: an ordered list of (system, backend) stages.
//!
//! The executor, not the system, opens the tracing span around each run, so every system
//! is timed the same way and a profiler sees the step as the list it is.

use std::fmt;

use crate::access::{Use, View};
use crate::driver::Clock;
use crate::error::StepError;
use crate::field::Field;
use crate::gpu::GpuColumns;
use crate::state::SimState;

/// Profiling category (PHYSICS.md, "Profiling categories").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Category {
    /// Neighbour list.
    Nl,
    /// Particle interaction.
    Pi,
    /// System update.
    Su,
}

impl Category {
    pub fn as_str(self) -> &'static str {
        match self {
            Category::Nl => "NL",
            Category::Pi => "PI",
            Category::Su => "SU",
        }
    }
}

impl fmt::Display for Category {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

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

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Schedule {
    EveryStep,
    /// Steps N, 2N, 3N... (not step 0).
    Every(u32),
    /// The first step at or after each multiple of this many simulated seconds.
    Period(f64),
}

impl fmt::Display for Schedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Schedule::EveryStep => f.write_str("every step"),
            Schedule::Every(n) => write!(f, "every {n} steps"),
            Schedule::Period(t) => write!(f, "every {t} s"),
        }
    }
}

/// What a system is, independent of how it runs.
#[derive(Debug)]
pub struct SystemInfo {
    /// One verb: the module, the shader, the span and the profile row share it.
    pub name: &'static str,
    pub category: Category,
    pub reads: &'static [Field],
    pub writes: &'static [Field],
}

/// What a GPU twin's step left for the host once the step's counters are back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Finish {
    /// Nothing more to do.
    Done,
    /// The host must look at the result (an exclusion to log, a non-finite value to
    /// diagnose): the executor brings the system's fields to the host and calls
    /// `finish_on_host`.
    OnHost,
}

pub trait System: Send {
    fn info(&self) -> &'static SystemInfo;

    /// The span the executor enters around each run. Its name must be `info().name`;
    /// it is built by the system only because tracing needs span names at compile time.
    fn span(&self) -> tracing::Span;

    fn schedule(&self) -> Schedule {
        Schedule::EveryStep
    }

    /// The CPU twin, on the view of the state that `info()` declares.
    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError>;

    /// Whether the system has a GPU twin (`run_gpu`).
    fn has_gpu(&self) -> bool {
        false
    }

    /// Runs the GPU twin on the columns `gpu` holds; the executor has made every field the
    /// system reads or writes current on the GPU. `v` holds the host-side fields the system
    /// declares (the constants, the logs). Only called when `has_gpu` is true.
    fn run_gpu(&mut self, v: &mut View, gpu: &mut GpuColumns) -> Result<(), StepError> {
        let _ = (v, gpu);
        unreachable!(
            "{} has no GPU twin; the pipeline's assembly checks",
            self.info().name
        )
    }

    /// After a step in which this system ran on the GPU, once the step's counters are
    /// back on the host (`gpu.last`): where a GPU twin hands the host what it must act
    /// on (a dt to record) without a readback of its own, or asks for one.
    fn finish_gpu(&mut self, v: &mut View, gpu: &GpuColumns) -> Result<Finish, StepError> {
        let _ = (v, gpu);
        Ok(Finish::Done)
    }

    /// Hands the host what the GPU twin still holds back for it (gauge samples kept on
    /// the GPU until a batch of them is full). The executor calls it whenever it makes
    /// the host's copies current (`Pipeline::sync`: before every output and at the end
    /// of a run), so whatever reads the state then finds it complete.
    fn flush_gpu(&mut self, v: &mut View, gpu: &GpuColumns) {
        let _ = (v, gpu);
    }

    /// After `finish_gpu` asked for it, on host copies of every field the system
    /// declares: by default the CPU twin runs again there, to log or diagnose what the
    /// GPU found.
    fn finish_on_host(&mut self, v: &mut View) -> Result<(), StepError> {
        self.run_cpu(v)
    }
}

/// The span for a system: `system_span!("bin", Category::Nl)`.
#[macro_export]
macro_rules! system_span {
    ($name:literal, $category:expr) => {
        tracing::info_span!($name, category = $category.as_str())
    };
}

/// `info` and `span` of a system with one declaration, inside its `impl System`:
/// `declared!("bin", INFO);`, or `declared!("bin", INFO, gpu);` for a system with a GPU
/// twin (`has_gpu`). The name is given again because tracing needs span names at compile
/// time; a test checks it is the declaration's.
#[macro_export]
macro_rules! declared {
    ($name:literal, $info:expr) => {
        fn info(&self) -> &'static $crate::SystemInfo {
            &$info
        }

        fn span(&self) -> tracing::Span {
            $crate::system_span!($name, $info.category)
        }
    };
    ($name:literal, $info:expr, gpu) => {
        $crate::declared!($name, $info);

        fn has_gpu(&self) -> bool {
            true
        }
    };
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

/// Fields that persist from step to step; any other field must be written by an earlier
/// stage of the same step before a stage reads it.
const PERSISTENT: &[Field] = &[
    Field::Position,
    Field::Velocity,
    Field::VelocityPrev,
    Field::Density,
    Field::DensityPrev,
    Field::Pressure,
    Field::Kind,
    Field::Id,
    Field::TimeStepNext,
    Field::GhostOffset,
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
            for stage in self.stages.iter_mut().filter(|s| s.backend == Backend::Gpu) {
                let info = stage.system.info();
                gpu.enter(info);
                stage.system.flush_gpu(&mut View::new(info, state), gpu);
                gpu.leave();
            }
        }
    }

    /// Checks that every stage reads only what persists or what an earlier stage wrote.
    pub fn check_order(&self) -> Result<(), String> {
        let mut written: Vec<Field> = PERSISTENT.to_vec();
        for stage in &self.stages {
            let info = stage.system.info();
            if let Some(f) = info.reads.iter().find(|f| !written.contains(f)) {
                return Err(format!(
                    "system `{}` reads `{f}` before any earlier system writes it",
                    info.name
                ));
            }
            written.extend_from_slice(info.writes);
        }
        Ok(())
    }

    pub fn contains(&self, name: &str) -> bool {
        self.stages.iter().any(|s| s.system.info().name == name)
    }

    /// Runs one step's stages in order (the clock is advanced by the caller).
    pub fn run(&mut self, state: &mut SimState) -> Result<(), StepError> {
        let mut ran_gpu = Vec::new();
        for (index, stage) in self.stages.iter_mut().enumerate() {
            if !stage.is_due(state.step, state.time) {
                continue;
            }
            let info = stage.system.info();
            let device = stage.backend == Backend::Gpu;
            // Writes are read-modify-write (a system may write part of a column), so
            // both what a stage reads and what it writes must be current on its side.
            if let Some(gpu) = &mut self.gpu {
                for &f in on_gpu(info.reads.iter().chain(info.writes)) {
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
                        if ran_gpu.is_empty() {
                            let n = state.particles.len() as u32;
                            gpu.begin_step(&state.params, &state.grid.uniform(n));
                        }
                        ran_gpu.push(index);
                        gpu.enter(info);
                        let ran = stage.system.run_gpu(&mut View::new(info, state), gpu);
                        gpu.leave();
                        ran?
                    }
                }
            }
            // A system that drops particles (a reorder) drops them from the columns it
            // writes; the executor keeps every other column the same length.
            state.particles.truncate(state.particles.pos.len());
            if let Some(gpu) = &mut self.gpu {
                for &f in on_gpu(info.writes.iter()) {
                    gpu.wrote(f, device);
                }
            }
        }
        if let (Some(gpu), false) = (&mut self.gpu, ran_gpu.is_empty()) {
            gpu.finish_step(state);
            for index in ran_gpu {
                let system = &mut self.stages[index].system;
                let info = system.info();
                gpu.enter(info);
                let finish = system.finish_gpu(&mut View::new(info, state), gpu);
                gpu.leave();
                if finish? == Finish::OnHost {
                    for &f in on_gpu(info.reads.iter().chain(info.writes)) {
                        gpu.to_host(state, f);
                    }
                    system.finish_on_host(&mut View::new(info, state))?;
                    for &f in on_gpu(info.writes.iter()) {
                        gpu.wrote(f, false);
                    }
                }
            }
        }
        Ok(())
    }

    /// The host's state, with `fields` made current there and marked written there,
    /// for a change from outside the step (a fault injection): the next GPU stage then
    /// uploads the change instead of trusting its own, older copy.
    pub fn host_mut<'a>(&mut self, state: &'a mut SimState, fields: &[Field]) -> &'a mut SimState {
        if let Some(gpu) = &mut self.gpu {
            for &f in on_gpu(fields.iter()) {
                gpu.to_host(state, f);
                gpu.wrote(f, false);
            }
        }
        state
    }
}

/// The fields of a declaration that have a GPU copy to keep current.
fn on_gpu<'a>(fields: impl Iterator<Item = &'a Field>) -> impl Iterator<Item = &'a Field> {
    fields.filter(|f| f.on_gpu())
}

/// Runs one system's CPU twin on `s` through its view, outside any pipeline: for tests
/// and tools that drive a system alone.
pub fn run_alone(system: &mut dyn System, s: &mut SimState) -> Result<(), StepError> {
    let result = system.run_cpu(&mut View::new(system.info(), s));
    s.particles.truncate(s.particles.pos.len());
    result
}
