//! `sluice`: run, plan and benchmark SPH scenes from the command line.

mod bench;
mod cli;
mod diff;
mod memory;
mod plan;
mod profile;
mod restart;
mod run;
mod stress;
mod summary;
mod validate;
mod validation;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Run(args) => run::run(&args),
        cli::Command::Plan(args) => plan::plan(&args),
        cli::Command::Bench(args) => bench::bench(&args),
        cli::Command::Validate(args) => validate::validate(&args),
        cli::Command::ProfileDiff(args) => diff::profile_diff(&args),
        cli::Command::Stress(args) => stress::stress(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// What the command line reports: a user's mistake (2) or a run that failed (1).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Scene(#[from] sluice_engine::SceneError),
    #[error("{0}")]
    Step(#[from] sluice_engine::StepError),
    /// A command-line value that makes no sense.
    #[error("{0}")]
    Usage(String),
    #[error("{0}")]
    Other(String),
}

impl CliError {
    fn exit_code(&self) -> u8 {
        match self {
            CliError::Scene(_) | CliError::Usage(_) => 2,
            CliError::Step(_) | CliError::Other(_) => 1,
        }
    }
}
