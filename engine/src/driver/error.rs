//! Why a driven run stopped or could not start.

use std::path::{Path, PathBuf};

use crate::error::{SceneError, StepError};

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("{0}")]
    Step(#[from] StepError),
    /// What the caller asked for makes no sense (a bad option, a checkpoint of
    /// another scene): the caller's mistake, not the run's.
    #[error("{0}")]
    Input(String),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{0}")]
    Other(String),
    /// A signal stopped the run at the end of a step, its end state written as the
    /// checkpoint in `dir`: for a caller that runs it to an end (`sluice validate`),
    /// no result, and a run to go on with.
    #[error(
        "{}; the checkpoint in {} is whole",
        super::stopped_at(*signal, *step, *time),
        dir.display()
    )]
    Interrupted {
        signal: usize,
        step: u64,
        time: f64,
        dir: PathBuf,
    },
}

impl RunError {
    /// Whether the caller's input is at fault (a scene, an option), not the run.
    pub fn is_input(&self) -> bool {
        matches!(self, RunError::Scene(_) | RunError::Input(_))
    }

    /// An I/O error on `path`, for `map_err`.
    pub fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
        move |source| RunError::Io {
            path: path.to_owned(),
            source,
        }
    }
}
