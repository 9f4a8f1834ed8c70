//! Errors a user can cause (a scene) and errors a run can hit (a step).
//!
//! Both are meant to be read by a person: each names where the problem is (file, line,
//! column, field; or step, time, particle) and what was expected.

use std::path::PathBuf;

use crate::field::Field;

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{path}: cannot read the scene: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}:{col}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        col: usize,
        message: String,
    },
    /// A field that breaks a rule. `at` is the field's line and column in the file, where
    /// the file gives it and its value came from there (`located`); the checks run on
    /// the parsed scene, which has no positions.
    #[error("{path}{}: `{field}` is {value}: {expected}", place(.at))]
    Invalid {
        path: PathBuf,
        at: Option<(usize, usize)>,
        field: String,
        value: String,
        expected: String,
    },
    #[error("{path}: output folder cannot be written: {source}")]
    Output {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

fn place(at: &Option<(usize, usize)>) -> String {
    at.map(|(line, col)| format!(":{line}:{col}"))
        .unwrap_or_default()
}

impl SceneError {
    pub fn path(&self) -> &std::path::Path {
        match self {
            SceneError::Io { path, .. }
            | SceneError::Parse { path, .. }
            | SceneError::Invalid { path, .. }
            | SceneError::Output { path, .. } => path,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error(
        "step {step}, t = {time:.6} s: the time step is not finite (dt = {dt}); \
         max |dv/dt| = {max_acc}, max |v| = {max_vel}, max |v.r|/(r^2+eta^2) = {max_visc}"
    )]
    NonFiniteDt {
        step: u64,
        time: f64,
        dt: f32,
        max_acc: f32,
        max_vel: f32,
        max_visc: f32,
    },
    #[error(
        "step {step}, t = {time:.6} s: {excluded} of {fluid} fluid particles excluded, \
         more than the scene's limit of {limit} (run.max_excluded_fraction); \
         the last was particle {last_id}: {last_reason}"
    )]
    TooManyExcluded {
        step: u64,
        time: f64,
        excluded: usize,
        fluid: usize,
        limit: f64,
        last_id: u32,
        last_reason: String,
    },
    #[error(
        "step {step}, t = {time:.6} s: the scheme's time step {dt:e} s is below run.dt_min = \
         {dt_min:e} s; {clamped} steps have been clamped, more than the scene's limit of \
         {limit} (run.max_clamped_steps)"
    )]
    TooManyClamped {
        step: u64,
        time: f64,
        /// The step the scheme asked for, before the clamp raised it to `dt_min`.
        dt: f32,
        dt_min: f32,
        clamped: u64,
        limit: u64,
    },
    /// What a rank received from another could not be read.
    #[error("step {step}: rank {rank}: {message}")]
    Comm {
        step: u64,
        rank: usize,
        message: String,
    },
    /// The GPU failed under the step: what it computed since is not trusted, and the
    /// run's last checkpoint is the state to go on from, on any backend.
    #[error(
        "step {step}, t = {time:.6} s: {message}; the run's last checkpoint is whole \
         (checkpoints do not depend on the backend): go on from it on the CPU with \
         --restart and --backend cpu"
    )]
    Device {
        step: u64,
        time: f64,
        message: String,
    },
    #[error("step {step}, t = {time:.6} s: {kind} particle {id} has {field} = {value}")]
    NonFinite {
        step: u64,
        time: f64,
        id: u32,
        kind: &'static str,
        field: Field,
        value: String,
    },
}
