//! Checks across cases. `DtScaling`: where c0 sets the time step (dt_cv = h / c0 while
//! c0 > 10 max|v| and the viscous term is small), the smallest dt of two runs of one
//! scene differing only in c0 must be in the inverse ratio of their c0.

use std::collections::BTreeMap;

use serde::Serialize;

use super::manifest::Check;
use super::runner::CaseRun;

/// One pair of cases of a check.
#[derive(Clone, Debug, Serialize)]
pub struct PairCheck {
    pub a: String,
    pub b: String,
    /// min dt of a over min dt of b.
    pub dt_ratio: f64,
    /// c0 of b over c0 of a: what the dt ratio is if dt scales as 1/c0.
    pub c0_ratio: f64,
    /// |dt_ratio / c0_ratio - 1|.
    pub departure: f64,
    pub ok: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct CheckResult {
    pub what: String,
    pub holds_expected: bool,
    pub pairs: Vec<PairCheck>,
    /// Whether the check came out as the manifest says (None: not run, a case missing
    /// or failed).
    pub as_expected: Option<bool>,
}

pub fn run_check(check: &Check, runs: &BTreeMap<String, CaseRun>) -> CheckResult {
    let Check::DtScaling {
        cases,
        until,
        tolerance,
        holds,
    } = check;
    let what = format!(
        "min dt{} scales as 1/c0 within {:.0}%: {}",
        until.map_or(String::new(), |u| format!(" up to t = {u} s")),
        100.0 * tolerance,
        cases.join(", ")
    );
    let mut pairs = Vec::new();
    let mut complete = true;
    for w in cases.windows(2) {
        let (Some(ra), Some(rb)) = (runs.get(&w[0]), runs.get(&w[1])) else {
            complete = false;
            continue;
        };
        let (Some(da), Some(db)) = (ra.dt_min(*until), rb.dt_min(*until)) else {
            complete = false;
            continue;
        };
        let dt_ratio = da as f64 / db as f64;
        let c0_ratio = rb.c0 as f64 / ra.c0 as f64;
        let departure = (dt_ratio / c0_ratio - 1.0).abs();
        pairs.push(PairCheck {
            a: w[0].clone(),
            b: w[1].clone(),
            dt_ratio,
            c0_ratio,
            departure,
            ok: departure <= *tolerance,
        });
    }
    let as_expected = complete.then(|| pairs.iter().all(|p| p.ok) == *holds);
    CheckResult {
        what,
        holds_expected: *holds,
        pairs,
        as_expected,
    }
}
