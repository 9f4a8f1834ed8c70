//! `sluice stress`: runs every case of the manifest, prints the report, and fails if
//! any case or check turned out other than its manifest says.

use std::collections::BTreeMap;
use std::path::Path;

use super::checks::run_check;
use super::expect::judge;
use super::manifest::{self, Check};
use super::report::{CaseReport, SuiteReport};
use super::runner::{RunConfig, run_case};
use crate::CliError;
use crate::cli::StressArgs;

pub fn stress(args: &StressArgs) -> Result<(), CliError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::Other(format!("cannot start the worker threads: {e}")))?;
    pool.install(|| execute(args))
}

fn execute(args: &StressArgs) -> Result<(), CliError> {
    let suite = manifest::load(&args.manifest)?;
    if let Some(name) = args
        .only
        .iter()
        .find(|n| !suite.cases.iter().any(|c| &c.name == *n))
    {
        let names: Vec<&str> = suite.cases.iter().map(|c| c.name.as_str()).collect();
        return Err(CliError::Usage(format!(
            "--only {name}: {} has no such case (it has {})",
            args.manifest.display(),
            names.join(", ")
        )));
    }
    let cases: Vec<_> = suite
        .cases
        .iter()
        .filter(|c| args.only.is_empty() || args.only.contains(&c.name))
        .collect();
    let config = RunConfig {
        manifest_dir: args.manifest.parent().unwrap_or(Path::new(".")),
        backend: args.backend.as_deref(),
        full: args.full,
        out: args.out.as_deref(),
    };
    let mut runs = BTreeMap::new();
    let mut reports = Vec::new();
    for (k, case) in cases.iter().enumerate() {
        eprintln!("stress {}/{}: {} ...", k + 1, cases.len(), case.name);
        let run = run_case(case, &config)?;
        let verdict = judge(case, &run);
        let report = CaseReport::new(case, &run, &verdict);
        eprintln!(
            "stress {}/{}: {} {} in {:.1} s ({} steps), {}",
            k + 1,
            cases.len(),
            case.name,
            if report.survived {
                "survived"
            } else {
                "failed"
            },
            run.wall_s,
            run.steps,
            if verdict.as_expected {
                "as expected"
            } else {
                "NOT as expected"
            }
        );
        reports.push(report);
        runs.insert(case.name.clone(), run);
    }
    // A check is run only when every case it names was; it would say nothing otherwise.
    let checks: Vec<_> = suite
        .checks
        .iter()
        .filter(|c| {
            let Check::DtScaling { cases, .. } = c;
            cases.iter().all(|n| runs.contains_key(n))
        })
        .map(|c| run_check(c, &runs))
        .collect();
    let all_as_expected =
        reports.iter().all(|r| r.as_expected) && checks.iter().all(|c| c.as_expected == Some(true));
    let report = SuiteReport {
        manifest: args.manifest.display().to_string(),
        size: if args.full { "full" } else { "CI" },
        backend: args
            .backend
            .clone()
            .unwrap_or_else(|| "each scene's own (cpu unless it names one)".to_owned()),
        cases: reports,
        checks,
        all_as_expected,
    };
    println!("{}", report.to_text());
    if let Some(dir) = &args.out {
        let pairs: Vec<_> = cases.iter().map(|c| (*c, &runs[&c.name])).collect();
        report.write(dir, &pairs)?;
        println!("report: {}", dir.join("report.md").display());
    }
    if all_as_expected {
        return Ok(());
    }
    let unexpected: Vec<&str> = report
        .cases
        .iter()
        .filter(|c| !c.as_expected)
        .map(|c| c.name.as_str())
        .chain(
            report
                .checks
                .iter()
                .filter(|c| c.as_expected != Some(true))
                .map(|c| c.what.as_str()),
        )
        .collect();
    Err(CliError::Other(format!(
        "{} of the stress suite did not turn out as its manifest expects: {}",
        unexpected.len(),
        unexpected.join("; ")
    )))
}
