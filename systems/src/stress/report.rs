//! The suite's report: one table row per case (text for the terminal, Markdown for
//! docs), the details of each case below it, the checks across cases, and the files of
//! `--out`: `report.md`, `report.json` and `<case>/energy.csv`.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use serde::Serialize;
use sluice_engine::output::write_atomic;

use super::checks::CheckResult;
use super::expect::{BoundCheck, Verdict, fmt_value};
use super::manifest::{Case, Metric};
use super::runner::{CaseRun, case_dir};
use sluice_engine::driver::RunError;

/// Every metric, in the order the JSON report lists them.
const METRICS: [Metric; 15] = [
    Metric::DensityVariation,
    Metric::SpeedOverC0,
    Metric::ComDriftOverDp,
    Metric::EnergyGain,
    Metric::EnergyChange,
    Metric::PressureErrorMid,
    Metric::PressureErrorBottom,
    Metric::Excluded,
    Metric::ExcludedShare,
    Metric::ExcludedOutOfDomain,
    Metric::ExcludedDensity,
    Metric::ExcludedNonFinite,
    Metric::ClampedSteps,
    Metric::DtMin,
    Metric::Steps,
];

/// A case as the JSON report holds it.
#[derive(Serialize)]
pub struct CaseReport {
    pub name: String,
    pub scene: String,
    pub about: String,
    pub expected: &'static str,
    pub survived: bool,
    pub error: Option<String>,
    pub as_expected: bool,
    pub differences: Vec<String>,
    pub bounds: Vec<BoundCheck>,
    pub metrics: BTreeMap<String, Option<f64>>,
    pub fluid: usize,
    pub boundary: usize,
    pub dp: f32,
    pub c0: f32,
    pub steps: u64,
    pub simulated_s: f64,
    pub end_time: f64,
    pub wall_s: f64,
    pub energy_first: Option<f64>,
    pub energy_last: Option<f64>,
    pub energy_max: Option<f64>,
    pub excluded: BTreeMap<String, usize>,
    pub dt_min: Option<f32>,
    pub clamped_steps: u64,
    pub written: Option<super::outputs::Written>,
}

impl CaseReport {
    pub fn new(case: &Case, r: &CaseRun, v: &Verdict) -> CaseReport {
        let energies = r.samples.iter().map(|s| s.energy());
        CaseReport {
            name: case.name.clone(),
            scene: case.scene.display().to_string(),
            about: case.about.clone(),
            expected: case.expect.label(),
            survived: r.error.is_none(),
            error: r.error.as_ref().map(ToString::to_string),
            as_expected: v.as_expected,
            differences: v.differences.clone(),
            bounds: v.bounds.clone(),
            metrics: METRICS
                .iter()
                .map(|m| (format!("{m:?}"), m.of(r, None)))
                .collect(),
            fluid: r.fluid,
            boundary: r.boundary,
            dp: r.dp,
            c0: r.c0,
            steps: r.steps,
            simulated_s: r.time,
            end_time: r.end_time,
            wall_s: r.wall_s,
            energy_first: r.samples.first().map(|s| s.energy()),
            energy_last: r.samples.last().map(|s| s.energy()),
            energy_max: energies.reduce(f64::max),
            excluded: r
                .excluded
                .iter()
                .map(|(k, v)| ((*k).to_owned(), *v))
                .collect(),
            dt_min: r.dt_min(None),
            clamped_steps: r.clamped_steps,
            written: r.written.clone(),
        }
    }
}

#[derive(Serialize)]
pub struct SuiteReport {
    pub manifest: String,
    pub size: &'static str,
    pub backend: String,
    pub cases: Vec<CaseReport>,
    pub checks: Vec<CheckResult>,
    pub all_as_expected: bool,
}

const HEADER: [&str; 12] = [
    "case",
    "expected",
    "outcome",
    "as expected",
    "particles",
    "steps",
    "max |rho/rho0-1|",
    "energy first / last / max",
    "excluded",
    "min dt",
    "clamped",
    "wall s",
];

fn row(c: &CaseReport) -> [String; 12] {
    let opt = |v: Option<f64>| v.map_or("-".to_owned(), fmt_value);
    let excluded = if c.excluded.is_empty() {
        "0".to_owned()
    } else {
        c.excluded
            .iter()
            .map(|(k, n)| format!("{n} {k}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    [
        c.name.clone(),
        c.expected.to_owned(),
        if c.survived { "survived" } else { "failed" }.to_owned(),
        if c.as_expected { "yes" } else { "NO" }.to_owned(),
        format!("{} + {}", c.fluid, c.boundary),
        c.steps.to_string(),
        opt(c.metrics["DensityVariation"]),
        [c.energy_first, c.energy_last, c.energy_max]
            .map(|e| e.map_or("-".to_owned(), fmt_energy))
            .join(" / "),
        excluded,
        opt(c.dt_min.map(f64::from)),
        c.clamped_steps.to_string(),
        format!("{:.1}", c.wall_s),
    ]
}

/// An energy to 6 significant digits: its changes are small beside it.
fn fmt_energy(e: f64) -> String {
    let magnitude = e.abs().log10().floor();
    if e == 0.0 || !(-2.0..6.0).contains(&magnitude) {
        return format!("{e:.5e}");
    }
    format!("{e:.*}", (5.0 - magnitude) as usize)
}

/// A Markdown table cell: a `|` in it would end the cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The details of a case: what it is, its diagnosis, its bounds, what differed.
fn details(c: &CaseReport, out: &mut String) {
    let _ = writeln!(out, "- `{}` ({}): {}", c.name, c.scene, c.about);
    let _ = writeln!(
        out,
        "  dp = {}, c0 = {} m/s, {:.4} of {} s simulated",
        c.dp, c.c0, c.simulated_s, c.end_time
    );
    if let Some(e) = &c.error {
        let _ = writeln!(out, "  diagnosis: {e}");
    }
    for b in &c.bounds {
        let _ = writeln!(out, "  {}", b.describe());
    }
    if let Some(w) = &c.written {
        let _ = writeln!(
            out,
            "  written before the end: {} snapshots{}, {}",
            w.snapshots,
            w.gauge_rows
                .map_or(String::new(), |n| format!(", gauges.csv with {n} rows")),
            match &w.problem {
                None => "all read back whole".to_owned(),
                Some(p) => format!("NOT whole: {p}"),
            }
        );
    }
    for d in &c.differences {
        let _ = writeln!(out, "  UNEXPECTED: {d}");
    }
}

fn checks_text(checks: &[CheckResult], out: &mut String) {
    for c in checks {
        let verdict = match c.as_expected {
            Some(true) => "as expected",
            Some(false) => "NOT as expected",
            None => "not run (a case is missing or took no step)",
        };
        let _ = writeln!(
            out,
            "- {} (expected to {}): {verdict}",
            c.what,
            if c.holds_expected { "hold" } else { "fail" }
        );
        for p in &c.pairs {
            let _ = writeln!(
                out,
                "  {} / {}: min dt ratio {:.3}, c0 ratio {:.3}, off by {:.1}%{}",
                p.a,
                p.b,
                p.dt_ratio,
                p.c0_ratio,
                100.0 * p.departure,
                if p.ok { "" } else { " (outside)" }
            );
        }
    }
}

impl SuiteReport {
    /// Aligned columns for a terminal.
    pub fn to_text(&self) -> String {
        let rows: Vec<[String; 12]> = self.cases.iter().map(row).collect();
        let width: Vec<usize> = (0..HEADER.len())
            .map(|i| {
                rows.iter()
                    .map(|r| r[i].chars().count())
                    .chain([HEADER[i].len()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = format!(
            "stress suite {} ({} size, backend {})\n",
            self.manifest, self.size, self.backend
        );
        let line = |cells: Vec<&str>| {
            cells
                .iter()
                .zip(&width)
                .map(|(c, w)| format!("{c:<w$}"))
                .collect::<Vec<_>>()
                .join("  ")
                .trim_end()
                .to_owned()
        };
        let _ = writeln!(out, "{}", line(HEADER.to_vec()));
        for r in &rows {
            let _ = writeln!(out, "{}", line(r.iter().map(String::as_str).collect()));
        }
        self.append_details(&mut out, "\nchecks across cases:\n");
        out
    }

    pub fn to_markdown(&self) -> String {
        let mut out = format!(
            "Stress suite `{}`, {} size, backend `{}`.\n\n",
            self.manifest, self.size, self.backend
        );
        let header: Vec<String> = HEADER.iter().map(|h| cell(h)).collect();
        let _ = writeln!(out, "| {} |", header.join(" | "));
        let _ = writeln!(out, "|{}", "---|".repeat(HEADER.len()));
        for c in &self.cases {
            let cells: Vec<String> = row(c).iter().map(|c| cell(c)).collect();
            let _ = writeln!(out, "| {} |", cells.join(" | "));
        }
        self.append_details(&mut out, "\nChecks across cases:\n\n");
        out
    }

    /// After the table: each case's details, then the checks across cases under
    /// `checks_title` (where there are any).
    fn append_details(&self, out: &mut String, checks_title: &str) {
        out.push('\n');
        for c in &self.cases {
            details(c, out);
        }
        if !self.checks.is_empty() {
            out.push_str(checks_title);
            checks_text(&self.checks, out);
        }
    }

    /// `report.md`, `report.json` and each case's `energy.csv` under `dir`.
    pub fn write(&self, dir: &Path, runs: &[(&Case, &CaseRun)]) -> Result<(), RunError> {
        let io = |p: &Path, e: std::io::Error| RunError::Other(format!("{}: {e}", p.display()));
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        for (case, run) in runs {
            let folder = case_dir(dir, case);
            std::fs::create_dir_all(&folder).map_err(|e| io(&folder, e))?;
            let path = folder.join("energy.csv");
            write_atomic(&path, |w| {
                writeln!(
                    w,
                    "time,kinetic,potential,total,max_density_variation,max_speed,fluid"
                )?;
                for s in &run.samples {
                    writeln!(
                        w,
                        "{:.6},{:e},{:e},{:e},{:e},{:e},{}",
                        s.time,
                        s.kinetic,
                        s.potential,
                        s.energy(),
                        s.density_variation,
                        s.max_speed,
                        s.fluid
                    )?;
                }
                Ok(())
            })
            .map_err(|e| io(&path, e))?;
        }
        let md = dir.join("report.md");
        write_atomic(&md, |w| w.write_all(self.to_markdown().as_bytes()))
            .map_err(|e| io(&md, e))?;
        let json = dir.join("report.json");
        let text =
            serde_json::to_string_pretty(self).map_err(|e| RunError::Other(e.to_string()))?;
        write_atomic(&json, |w| w.write_all(text.as_bytes())).map_err(|e| io(&json, e))?;
        Ok(())
    }
}
