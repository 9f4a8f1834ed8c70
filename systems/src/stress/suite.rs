//! The whole suite: every case of a manifest (or those chosen), each judged against its
//! expected outcome, then the checks across cases.

use std::collections::BTreeMap;
use std::path::Path;

use sluice_engine::driver::RunError;

use super::checks::run_check;
use super::expect::judge;
use super::manifest::{self, Case, Check};
use super::report::{CaseReport, SuiteReport};
use super::runner::{CaseRun, RunConfig, run_case};

/// How the suite is run.
pub struct SuiteOptions<'a> {
    /// The manifest; scene paths in it are relative to its folder.
    pub manifest: &'a Path,
    /// Each case at its full size instead of its CI size.
    pub full: bool,
    /// Replaces every case scene's own backends.
    pub backend: Option<&'a str>,
    /// Cases that write put their files in `<out>/<case>/`.
    pub out: Option<&'a Path>,
    /// Only these cases (all if empty).
    pub only: &'a [String],
}

/// Where the suite stands, for a caller that shows it.
pub enum CaseEvent<'a> {
    Start {
        index: usize,
        of: usize,
        case: &'a Case,
    },
    Done {
        index: usize,
        of: usize,
        run: &'a CaseRun,
        report: &'a CaseReport,
    },
}

/// A suite that ran: its report, and each case with its run.
pub struct SuiteRun {
    pub report: SuiteReport,
    pub cases: Vec<Case>,
    pub runs: BTreeMap<String, CaseRun>,
}

impl SuiteRun {
    /// `report.md`, `report.json` and each case's `energy.csv` under `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), RunError> {
        let pairs: Vec<_> = self
            .cases
            .iter()
            .map(|c| (c, &self.runs[&c.name]))
            .collect();
        self.report.write(dir, &pairs)
    }
}

pub fn run_suite(
    options: &SuiteOptions,
    show: &mut dyn FnMut(CaseEvent),
) -> Result<SuiteRun, RunError> {
    let suite = manifest::load(options.manifest)?;
    if let Some(name) = options
        .only
        .iter()
        .find(|n| !suite.cases.iter().any(|c| &c.name == *n))
    {
        let names: Vec<&str> = suite.cases.iter().map(|c| c.name.as_str()).collect();
        return Err(RunError::Input(format!(
            "--only {name}: {} has no such case (it has {})",
            options.manifest.display(),
            names.join(", ")
        )));
    }
    let cases: Vec<Case> = suite
        .cases
        .iter()
        .filter(|c| options.only.is_empty() || options.only.contains(&c.name))
        .cloned()
        .collect();
    let config = RunConfig {
        manifest_dir: options.manifest.parent().unwrap_or(Path::new(".")),
        backend: options.backend,
        full: options.full,
        out: options.out,
    };
    let of = cases.len();
    let mut runs = BTreeMap::new();
    let mut reports = Vec::new();
    for (index, case) in cases.iter().enumerate() {
        show(CaseEvent::Start { index, of, case });
        let run = run_case(case, &config)?;
        let verdict = judge(case, &run);
        let report = CaseReport::new(case, &run, &verdict);
        show(CaseEvent::Done {
            index,
            of,
            run: &run,
            report: &report,
        });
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
        manifest: options.manifest.display().to_string(),
        size: if options.full { "full" } else { "CI" },
        backend: options.backend.map_or_else(
            || "each scene's own (cpu unless it names one)".to_owned(),
            str::to_owned,
        ),
        cases: reports,
        checks,
        all_as_expected,
    };
    Ok(SuiteRun {
        report,
        cases,
        runs,
    })
}

impl SuiteReport {
    /// The cases and checks that did not turn out as the manifest expects.
    pub fn unexpected(&self) -> Vec<&str> {
        self.cases
            .iter()
            .filter(|c| !c.as_expected)
            .map(|c| c.name.as_str())
            .chain(
                self.checks
                    .iter()
                    .filter(|c| c.as_expected != Some(true))
                    .map(|c| c.what.as_str()),
            )
            .collect()
    }
}
