//! `sluice`: run, plan and benchmark SPH scenes from the command line.

mod bench;
mod cli;
mod diff;
mod error;
#[cfg(feature = "mpi")]
mod mpi_world;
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
    quiet_on_a_closed_pipe();
    let cli = cli::Cli::parse();
    let result = world::join().and_then(|world| match (cli.command, world) {
        (cli::Command::Run(args), world) => run::run(&args, world),
        (_, Some(_)) => Err(CliError::Usage(
            "only `sluice run` runs as several MPI ranks; start the others without mpirun".into(),
        )),
        (command, None) => other(command),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// Rust starts a program with SIGPIPE ignored, so a print to a reader that has gone
/// (`sluice plan scene.ron | head`) panics with a backtrace. With the default action
/// the process ends as `cat` or `grep` would. Output files are unaffected: each is
/// written to a temporary file and renamed.
fn quiet_on_a_closed_pipe() {
    // SAFETY: called first in `main`, before any thread starts; resetting a signal's
    // disposition to its default installs no handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Every command but `run`, which alone runs distributed.
fn other(command: cli::Command) -> Result<(), CliError> {
    match command {
        cli::Command::Run(args) => run::run(&args, None),
        cli::Command::Plan(args) => plan::plan(&args),
        cli::Command::Bench(args) => bench::bench(&args),
        cli::Command::Validate(args) => validate::validate(&args),
        cli::Command::ProfileDiff(args) => diff::profile_diff(&args),
        cli::Command::Stress(args) => stress::stress(&args),
    }
}
