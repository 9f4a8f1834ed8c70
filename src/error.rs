use sluice_engine::driver::RunError;

/// What the command line reports: a user's mistake (2) or a run that failed (1).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Scene(#[from] sluice_engine::SceneError),
    #[error("{0}")]
    Step(#[from] sluice_engine::StepError),
    #[error(transparent)]
    Run(#[from] RunError),
    /// A command-line value that makes no sense.
    #[error("{0}")]
    Usage(String),
    #[error("{0}")]
    Other(String),
    /// Stopped by a signal, its files whole: exits as a shell reports the signal.
    #[error("{message}")]
    Interrupted { signal: usize, message: String },
}

impl CliError {
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Scene(_) | CliError::Usage(_) => 2,
            CliError::Run(e) if e.is_input() => 2,
            CliError::Step(_) | CliError::Run(_) | CliError::Other(_) => 1,
            CliError::Interrupted { signal, .. } => (128 + signal).min(255) as u8,
        }
    }
}
