//! `sluice`: run, plan and benchmark SPH scenes from the command line.

mod bench;
mod cli;
mod diff;
mod error;
mod partition;
mod plan;
mod progress;
mod run;
mod stress;
mod validate;
mod world;

use std::process::ExitCode;

use clap::Parser;
pub use error::CliError;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let result = world::refuse_several_ranks().and_then(|()| match cli.command {
        cli::Command::Run(args) => run::run(&args),
        cli::Command::Plan(args) => plan::plan(&args),
        cli::Command::Bench(args) => bench::bench(&args),
        cli::Command::Validate(args) => validate::validate(&args),
        cli::Command::ProfileDiff(args) => diff::profile_diff(&args),
        cli::Command::Stress(args) => stress::stress(&args),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
