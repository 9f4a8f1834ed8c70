//! `sluice stress`: runs the suite, prints the report, and fails if any case or check
//! turned out other than its manifest says.

use sluice_systems::stress::{CaseEvent, SuiteOptions, run_suite};

use crate::CliError;
use crate::cli::StressArgs;

pub fn stress(args: &StressArgs) -> Result<(), CliError> {
    crate::run::in_pool(args.threads, || execute(args))
}

fn show(event: CaseEvent) {
    match event {
        CaseEvent::Start { index, of, case } => {
            eprintln!("stress {}/{of}: {} ...", index + 1, case.name);
        }
        CaseEvent::Done {
            index,
            of,
            run,
            report,
        } => eprintln!(
            "stress {}/{of}: {} {} in {:.1} s ({} steps), {}",
            index + 1,
            report.name,
            if report.survived {
                "survived"
            } else {
                "failed"
            },
            run.wall_s,
            run.steps,
            if report.as_expected {
                "as expected"
            } else {
                "NOT as expected"
            }
        ),
    }
}

fn execute(args: &StressArgs) -> Result<(), CliError> {
    let options = SuiteOptions {
        manifest: &args.manifest,
        full: args.full,
        backend: args.backend.as_deref(),
        out: args.out.as_deref(),
        only: &args.only,
    };
    let suite = run_suite(&options, &mut show)?;
    println!("{}", suite.report.to_text());
    if let Some(dir) = &args.out {
        suite.write(dir)?;
        println!("report: {}", dir.join("report.md").display());
    }
    if suite.report.all_as_expected {
        return Ok(());
    }
    let unexpected = suite.report.unexpected();
    Err(CliError::Other(format!(
        "{} of the stress suite did not turn out as its manifest expects: {}",
        unexpected.len(),
        unexpected.join("; ")
    )))
}
