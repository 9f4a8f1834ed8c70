//! Whether a case's run turned out as its manifest entry expects: the outcome (survived,
//! or failed with a diagnosis holding the given words and naming the injection), every
//! bound, and the files it wrote still whole.

use serde::Serialize;
use sluice_engine::StepError;

use super::manifest::{Bound, Case, Expect, Metric};
use super::runner::{CaseRun, Injected};

impl Metric {
    pub fn name(self) -> &'static str {
        match self {
            Metric::DensityVariation => "max |rho/rho0-1|",
            Metric::SpeedOverC0 => "max |v|/c0",
            Metric::ComDriftOverDp => "centre-of-mass drift/dp",
            Metric::EnergyGain => "energy gain",
            Metric::EnergyChange => "energy change",
            Metric::PressureErrorMid => "pressure error mid-depth",
            Metric::PressureErrorBottom => "pressure error bottom row",
            Metric::Excluded => "excluded",
            Metric::ExcludedShare => "excluded share",
            Metric::ExcludedOutOfDomain => "excluded: left the domain",
            Metric::ExcludedDensity => "excluded: density",
            Metric::ExcludedNonFinite => "excluded: not finite",
            Metric::ClampedSteps => "clamped steps",
            Metric::DtMin => "min dt",
            Metric::Steps => "steps",
        }
    }

    /// Whether the metric is taken over the run (and so can be bounded up to a time).
    pub fn is_sampled(self) -> bool {
        matches!(
            self,
            Metric::DensityVariation
                | Metric::SpeedOverC0
                | Metric::ComDriftOverDp
                | Metric::EnergyGain
                | Metric::EnergyChange
                | Metric::DtMin
        )
    }

    /// The metric's value for a run, over its samples up to `until` (all if None);
    /// None where the run does not measure it (no gravity for a pressure error, no
    /// energy to grow from).
    pub fn of(self, r: &CaseRun, until: Option<f64>) -> Option<f64> {
        let samples = || {
            r.samples
                .iter()
                .filter(move |s| until.is_none_or(|u| s.time <= u))
        };
        let over_samples =
            |f: fn(&super::measure::Sample) -> f64| samples().map(f).reduce(f64::max);
        let e0 = r.samples.first().map(|s| s.energy()).filter(|&e| e > 0.0);
        let excluded = |label: &str| r.excluded.get(label).copied().unwrap_or(0) as f64;
        match self {
            Metric::DensityVariation => over_samples(|s| s.density_variation),
            Metric::SpeedOverC0 => over_samples(|s| s.max_speed).map(|v| v / r.c0 as f64),
            Metric::ComDriftOverDp => {
                let first = r.samples.first()?.com?;
                samples()
                    .filter_map(|s| s.com)
                    .map(|c| super::measure::distance(c, first) / r.dp as f64)
                    .reduce(f64::max)
            }
            Metric::EnergyGain => Some((over_samples(|s| s.energy())? - e0?) / e0?),
            Metric::EnergyChange => {
                let e0 = e0?;
                samples()
                    .map(|s| (s.energy() - e0).abs() / e0)
                    .reduce(f64::max)
            }
            Metric::PressureErrorMid => r.pressure_error.0,
            Metric::PressureErrorBottom => r.pressure_error.1,
            Metric::Excluded => Some(r.excluded_total() as f64),
            Metric::ExcludedShare => Some(r.excluded_total() as f64 / r.fluid as f64),
            Metric::ExcludedOutOfDomain => Some(excluded("left the domain")),
            Metric::ExcludedDensity => Some(excluded("density out of range")),
            Metric::ExcludedNonFinite => Some(excluded("not finite")),
            Metric::ClampedSteps => Some(r.clamped_steps as f64),
            Metric::DtMin => r.dt_min(until).map(f64::from),
            Metric::Steps => Some(r.steps as f64),
        }
    }
}

/// One bound against its run's value.
#[derive(Clone, Debug, Serialize)]
pub struct BoundCheck {
    pub metric: Metric,
    pub value: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub until: Option<f64>,
    pub ok: bool,
}

impl BoundCheck {
    fn new(b: &Bound, r: &CaseRun) -> BoundCheck {
        let value = b.metric.of(r, b.until);
        let ok =
            value.is_some_and(|v| b.min.is_none_or(|lo| v >= lo) && b.max.is_none_or(|hi| v <= hi));
        BoundCheck {
            metric: b.metric,
            value,
            min: b.min,
            max: b.max,
            until: b.until,
            ok,
        }
    }

    pub fn describe(&self) -> String {
        let value = self.value.map_or("not measured".to_owned(), fmt_value);
        let range = match (self.min, self.max) {
            (Some(lo), Some(hi)) => format!("in [{}, {}]", fmt_value(lo), fmt_value(hi)),
            (Some(lo), None) => format!(">= {}", fmt_value(lo)),
            (None, Some(hi)) => format!("<= {}", fmt_value(hi)),
            (None, None) => String::new(),
        };
        format!(
            "{}{} {value} ({}expected {range})",
            self.metric.name(),
            self.until
                .map_or(String::new(), |t| format!(" up to t = {t} s")),
            if self.ok { "" } else { "NOT " }
        )
    }
}

/// A value in the fewest characters that keep 3 significant digits.
pub fn fmt_value(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e9 {
        format!("{v:.0}")
    } else if v.abs() >= 1e-2 && v.abs() < 1e4 {
        format!("{:.3}", v)
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_owned()
    } else {
        format!("{v:.2e}")
    }
}

/// What a case's run was held against, and what failed.
#[derive(Clone, Debug, Serialize)]
pub struct Verdict {
    pub as_expected: bool,
    pub bounds: Vec<BoundCheck>,
    /// Every way the run differs from its expectation, for the reader.
    pub differences: Vec<String>,
}

/// The words of a `Fail` expectation with the injection's values put in.
fn fill(word: &str, inj: Option<&Injected>) -> String {
    match inj {
        Some(i) => word
            .replace("{step}", &i.step.to_string())
            .replace("{particle}", &i.id.to_string())
            .replace("{field}", i.field.field().as_str())
            .replace("{time}", &format!("{:.6}", i.time)),
        None => word.to_owned(),
    }
}

pub fn judge(case: &Case, r: &CaseRun) -> Verdict {
    let mut differences = Vec::new();
    if let Some(why) = &r.injection_missed {
        differences.push(format!("the injection was not done: {why}"));
    }
    match (&case.expect, &r.error) {
        (Expect::Survive { .. }, Some(e)) => differences.push(format!("failed: {e}")),
        (Expect::Survive { .. }, None) => {}
        (Expect::Fail { .. }, None) => differences.push("survived, expected to fail".into()),
        (Expect::Fail { contains, .. }, Some(e)) => {
            let text = e.to_string();
            for w in contains {
                let w = fill(w, r.injected.as_ref());
                if !text.contains(&w) {
                    differences.push(format!("the error lacks {w:?}"));
                }
            }
            if let Some(i) = &r.injected {
                differences.extend(names_injection(e, i));
            }
            differences.extend(inconsistency(e, r));
        }
    }
    let bounds: Vec<BoundCheck> = case
        .expect
        .bounds()
        .iter()
        .map(|b| BoundCheck::new(b, r))
        .collect();
    differences.extend(bounds.iter().filter(|b| !b.ok).map(BoundCheck::describe));
    if let Some(w) = &r.written
        && let Some(p) = &w.problem
    {
        differences.push(format!("a file written before the end is not whole: {p}"));
    }
    Verdict {
        as_expected: differences.is_empty(),
        bounds,
        differences,
    }
}

/// A limit's diagnosis must agree with the run's own counters: the count it gives is the
/// run's, one past the limit, and the dt it names was below the floor it was raised to.
fn inconsistency(e: &StepError, r: &CaseRun) -> Option<String> {
    let ok = match *e {
        StepError::TooManyClamped {
            dt,
            dt_min,
            clamped,
            limit,
            ..
        } => dt < dt_min && clamped == limit + 1 && clamped == r.clamped_steps,
        StepError::TooManyExcluded {
            excluded,
            fluid,
            limit,
            ..
        } => {
            excluded as f64 > limit * fluid as f64
                && excluded == r.excluded_total()
                && fluid == r.fluid
        }
        _ => true,
    };
    (!ok).then(|| format!("the diagnosis disagrees with the run's counters: {e}"))
}

/// A failure after an injection must be the injection's: at its step and time, naming
/// its particle and field (as the diagnosis of a non-finite state does).
fn names_injection(e: &StepError, i: &Injected) -> Option<String> {
    match e {
        StepError::NonFinite {
            step,
            time,
            id,
            field,
            ..
        } if *step == i.step && *time == i.time && *id == i.id && *field == i.field.field() => None,
        StepError::NonFinite { .. } => Some(format!(
            "the diagnosis is not the injection's (step {}, t = {:.6} s, particle {}, {}): {e}",
            i.step,
            i.time,
            i.id,
            i.field.field()
        )),
        other => Some(format!(
            "expected a non-finite diagnosis of the injection, got: {other}"
        )),
    }
}
