//! The stability suite of `scenes/stress/suite.ron` (`sluice stress`): each case a
//! scene with an expected outcome (see `manifest.rs`), run through the driver.

mod checks;
mod expect;
mod inject;
mod manifest;
mod measure;
mod outputs;
mod report;
mod runner;
mod suite;

pub use checks::{CheckResult, PairCheck};
pub use expect::{BoundCheck, Verdict, fmt_value};
pub use inject::{Injected, Injector, Status};
pub use manifest::{Case, Check, Expect, Metric, Suite, load as load_manifest};
pub use measure::{Sample, sample};
pub use outputs::Written;
pub use report::{CaseReport, SuiteReport};
pub use runner::{CaseRun, RunConfig, case_dir, run_case};
pub use suite::{CaseEvent, SuiteOptions, SuiteRun, run_suite};
