//! The suite's manifest (`scenes/stress/suite.ron`): each case's scene, its sizes, what
//! is done to it, and the outcome it is expected to have, so that the suite is data and
//! a new case needs no code.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sluice_engine::SceneError;

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Suite {
    pub cases: Vec<Case>,
    /// Checks across cases, run once every case they name has run.
    #[serde(default)]
    pub checks: Vec<Check>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub name: String,
    /// The scene file, relative to the manifest's folder.
    pub scene: PathBuf,
    /// What the case stresses, one line for the report.
    pub about: String,
    /// The size CI runs (the default).
    #[serde(default)]
    pub ci: Size,
    /// The size `--full` runs.
    #[serde(default)]
    pub full: Size,
    /// Simulated seconds between samples of the measures (density, energy, speed).
    #[serde(default = "default_sample_interval")]
    pub sample_interval: f64,
    /// Something done to the state between two steps.
    #[serde(default)]
    pub inject: Option<Injection>,
    /// Write snapshots and gauges as `sluice run` does, and check after the run that
    /// every file written is whole and readable (a failing run must not lose them).
    #[serde(default)]
    pub write: bool,
    pub expect: Expect,
}

fn default_sample_interval() -> f64 {
    0.002
}

/// Overrides of the scene for one size; None keeps the scene's value.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Size {
    #[serde(default)]
    pub dp: Option<f32>,
    #[serde(default)]
    pub end_time: Option<f64>,
}

/// A NaN written into one particle's field just before step `step` runs.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Injection {
    pub step: u64,
    pub particle: Particle,
    pub field: InjectedField,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
pub enum Particle {
    /// The particle with this id.
    Id(u32),
    /// The n-th fluid particle (from 0) in id order: the same place in the block at any
    /// dp, which a fixed id is not (boundary particles take the first ids).
    Fluid(u32),
}

#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
pub enum InjectedField {
    Position,
    Velocity,
    Density,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub enum Expect {
    /// The run reaches its end time, with every bound met.
    Survive {
        #[serde(default)]
        bounds: Vec<Bound>,
    },
    /// The run stops with an error whose message holds every piece of `contains`, with
    /// every bound met. In a piece, `{step}`, `{particle}`, `{field}` and `{time}` stand
    /// for the injection's step, particle id, field name and the time it was done at.
    Fail {
        contains: Vec<String>,
        #[serde(default)]
        bounds: Vec<Bound>,
    },
}

impl Expect {
    pub fn bounds(&self) -> &[Bound] {
        match self {
            Expect::Survive { bounds } | Expect::Fail { bounds, .. } => bounds,
        }
    }

    pub fn label(&self) -> &'static str {
        match self {
            Expect::Survive { .. } => "survive",
            Expect::Fail { .. } => "fail",
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    pub metric: Metric,
    #[serde(default)]
    pub min: Option<f64>,
    #[serde(default)]
    pub max: Option<f64>,
    /// Only the samples (or steps, for `DtMin`) up to this simulated time: a bound on
    /// one phase of a run (a dam break's collapse, before its impact).
    #[serde(default)]
    pub until: Option<f64>,
}

/// What a case's run measures (see `measure.rs` for how each is taken).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Deserialize, Serialize)]
pub enum Metric {
    /// Largest |rho/rho0 - 1| over fluid particles and samples.
    DensityVariation,
    /// Largest fluid speed over c0.
    SpeedOverC0,
    /// Largest distance of the fluid's centre of mass from where it started, over dp.
    ComDriftOverDp,
    /// (largest E - first E) / first E, E the fluid's kinetic plus potential energy
    /// (heights from the domain's floor).
    EnergyGain,
    /// Largest |E - first E| / first E: gains and losses alike.
    EnergyChange,
    /// Relative error of the mean particle pressure at mid-depth against rho0 g d, at
    /// the end of the run.
    PressureErrorMid,
    /// The same in the lowest fluid row.
    PressureErrorBottom,
    Excluded,
    /// Excluded particles over the fluid particles the run started with.
    ExcludedShare,
    ExcludedOutOfDomain,
    ExcludedDensity,
    ExcludedNonFinite,
    ClampedSteps,
    /// The smallest dt of the run, seconds.
    DtMin,
    Steps,
}

/// A check across cases.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub enum Check {
    /// The smallest dt up to `until` (the whole run if None) of each case against the
    /// next one's: their ratio must be within `tolerance` (relative) of the inverse ratio
    /// of their c0 if `holds`, and outside it if not (an expected departure, said so).
    DtScaling {
        cases: Vec<String>,
        #[serde(default)]
        until: Option<f64>,
        tolerance: f64,
        #[serde(default = "yes")]
        holds: bool,
    },
}

fn yes() -> bool {
    true
}

/// Reads and validates a manifest; errors name the file and the field.
pub fn load(path: &Path) -> Result<Suite, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        path: path.to_owned(),
        source,
    })?;
    let suite: Suite = ron::Options::default()
        .from_str(&text)
        .map_err(|e| SceneError::Parse {
            path: path.to_owned(),
            line: e.span.start.line,
            col: e.span.start.col,
            message: e.code.to_string(),
        })?;
    validate(&suite, path).map_err(|e| e.located_in(&text, &[]))?;
    Ok(suite)
}

fn invalid(path: &Path, field: String, value: impl std::fmt::Debug, expected: &str) -> SceneError {
    SceneError::Invalid {
        path: path.to_owned(),
        at: None,
        field,
        value: format!("{value:?}"),
        expected: expected.to_owned(),
    }
}

fn validate(suite: &Suite, path: &Path) -> Result<(), SceneError> {
    if suite.cases.is_empty() {
        return Err(invalid(
            path,
            "cases".into(),
            "[]",
            "expected at least one case",
        ));
    }
    let mut names = BTreeSet::new();
    for (i, case) in suite.cases.iter().enumerate() {
        let at = |f: &str| format!("cases[{i}].{f}");
        if case.name.is_empty()
            || case
                .name
                .contains(|c: char| !c.is_ascii_graphic() || c == '/')
        {
            return Err(invalid(
                path,
                at("name"),
                &case.name,
                "expected a non-empty name of printable characters without `/` (it names a folder)",
            ));
        }
        if !names.insert(case.name.as_str()) {
            return Err(invalid(
                path,
                at("name"),
                &case.name,
                "expected a name no other case has",
            ));
        }
        for (size, s) in [("ci", case.ci), ("full", case.full)] {
            if let Some(dp) = s.dp
                && !(dp.is_finite() && dp > 0.0)
            {
                return Err(invalid(
                    path,
                    at(&format!("{size}.dp")),
                    dp,
                    "expected Some(dp) with dp > 0 in metres, or None",
                ));
            }
            if let Some(t) = s.end_time
                && !(t.is_finite() && t > 0.0)
            {
                return Err(invalid(
                    path,
                    at(&format!("{size}.end_time")),
                    t,
                    "expected Some(t) with t > 0 in seconds, or None",
                ));
            }
        }
        if !(case.sample_interval.is_finite() && case.sample_interval > 0.0) {
            return Err(invalid(
                path,
                at("sample_interval"),
                case.sample_interval,
                "expected a time > 0 in seconds",
            ));
        }
        if let Some(inj) = &case.inject
            && inj.step > u32::MAX as u64
        {
            return Err(invalid(
                path,
                at("inject.step"),
                inj.step,
                "expected a step below 2^32",
            ));
        }
        if let Expect::Fail { contains, .. } = &case.expect
            && contains.iter().any(|w| w.trim().is_empty())
        {
            return Err(invalid(
                path,
                at("expect.contains"),
                contains,
                "expected pieces of the error message, none empty",
            ));
        }
        for (j, b) in case.expect.bounds().iter().enumerate() {
            let field = at(&format!("expect.bounds[{j}]"));
            let finite = |v: Option<f64>| v.is_none_or(f64::is_finite);
            if (b.min.is_none() && b.max.is_none()) || !finite(b.min) || !finite(b.max) {
                return Err(invalid(
                    path,
                    field,
                    (b.min, b.max),
                    "expected a finite min, max or both",
                ));
            }
            if let (Some(lo), Some(hi)) = (b.min, b.max)
                && lo > hi
            {
                return Err(invalid(path, field, (lo, hi), "expected min <= max"));
            }
            if let Some(t) = b.until {
                if !b.metric.is_sampled() {
                    return Err(invalid(
                        path,
                        format!("{field}.until"),
                        t,
                        "expected None: only a measure taken over the run (DensityVariation, \
                         SpeedOverC0, ComDriftOverDp, EnergyGain, EnergyChange, DtMin) has \
                         a phase to bound",
                    ));
                }
                if !(t.is_finite() && t > 0.0) {
                    return Err(invalid(
                        path,
                        format!("{field}.until"),
                        t,
                        "expected Some(t) with t > 0 in seconds, or None",
                    ));
                }
            }
        }
    }
    for (i, check) in suite.checks.iter().enumerate() {
        let Check::DtScaling {
            cases,
            until,
            tolerance,
            ..
        } = check;
        let field = format!("checks[{i}] (DtScaling)");
        if cases.len() < 2 {
            return Err(invalid(
                path,
                format!("{field}.cases"),
                cases,
                "expected at least two cases to compare",
            ));
        }
        if let Some(name) = cases.iter().find(|c| !names.contains(c.as_str())) {
            return Err(invalid(
                path,
                format!("{field}.cases"),
                name,
                "expected the name of a case of this manifest",
            ));
        }
        if !(tolerance.is_finite() && *tolerance > 0.0) {
            return Err(invalid(
                path,
                format!("{field}.tolerance"),
                tolerance,
                "expected a relative tolerance > 0",
            ));
        }
        if let Some(t) = until
            && !(t.is_finite() && *t > 0.0)
        {
            return Err(invalid(
                path,
                format!("{field}.until"),
                t,
                "expected Some(t) with t > 0 in seconds, or None",
            ));
        }
    }
    Ok(())
}
