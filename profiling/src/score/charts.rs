//! The charts of a validation report: each gauge's history beside the experiment (the
//! paper's Figures 7-8); A_F and P_F of each gauge against cost, heights and pressures
//! in panels of their own; and the summary, one error per run against its cost, a line
//! per scheme and pipeline.

use std::path::Path;

use super::panels::{Line, Mark, Panel, plot_panels};
use super::paper::{TABLE_1, pressure_mean_errors};
use super::scoring::{GaugeScore, SUMMARY_GROUPS, mean_errors, measured_name};
use super::{Experiment, PlotError, Report, RunScore, plot_series, window};

/// The gauges of the per-gauge cost panels: the paper's Tables 1 (heights) and 2
/// (pressures, with Sluice's fluid-side probe beside each); the table has every gauge.
const HEIGHTS: &[&str] = &["H1", "H2", "H3", "H4"];
const PRESSURES: &[&str] = &["P1", "P1_fluid", "P2", "P2_fluid"];

#[derive(Clone, Copy)]
enum Cost {
    Wall,
    Particles,
}

impl Cost {
    fn of(self, run: &RunScore) -> f64 {
        match self {
            Cost::Wall => run.cost.wall_s,
            Cost::Particles => run.cost.particles as f64,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Cost::Wall => "wall time (s)",
            Cost::Particles => "particles",
        }
    }

    fn stem(self) -> &'static str {
        match self {
            Cost::Wall => "wall",
            Cost::Particles => "particles",
        }
    }

    /// A published error as a mark: where the paper's run cost is comparable
    /// (particles) a point at its count, else (its wall time was on other hardware) a
    /// level across the panel.
    fn mark(self, name: String, particles: f64, value: f64) -> Mark {
        match self {
            Cost::Wall => Mark::Level(name, value),
            Cost::Particles => Mark::Points(name, vec![(particles, value)]),
        }
    }
}

pub fn draw_charts(out: &Path, report: &Report, exp: &Experiment) -> Result<(), PlotError> {
    if report.runs.is_empty() {
        return Ok(());
    }
    series_charts(out, report, exp)?;
    for cost in [Cost::Wall, Cost::Particles] {
        for (file, metric) in [("af", Metric::Af), ("pf", Metric::Pf)] {
            let panels = [
                gauge_panel(report, cost, metric, "water heights", HEIGHTS),
                gauge_panel(report, cost, metric, "pressures", PRESSURES),
            ];
            let title = format!("{} of each gauge against {}", metric.name(), cost.label());
            plot_panels(
                out.join(format!("{file}_vs_{}.svg", cost.stem())),
                &title,
                2,
                &panels,
            )?;
        }
        plot_panels(
            out.join(format!("summary_vs_{}.svg", cost.stem())),
            &format!("error against {}: one point per run", cost.label()),
            2,
            &summary_panels(report, cost),
        )?;
    }
    Ok(())
}

/// Per gauge: the measured signal and every run on one chart (Figures 7-8).
fn series_charts(out: &Path, report: &Report, exp: &Experiment) -> Result<(), PlotError> {
    let (lo, hi) = report.window;
    let exp_range = window(&exp.time, lo, hi);
    for (name, _, _) in &report.runs[0].series {
        let measured = measured_name(name);
        let mut lines: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
        if let Some(signal) = exp.signal(measured) {
            lines.push((
                format!("experiment {measured}"),
                exp.time[exp_range.clone()].to_vec(),
                signal[exp_range.clone()].to_vec(),
            ));
        }
        for run in &report.runs {
            if let Some((_, t, v)) = run.series.iter().find(|(n, _, _)| n == name) {
                lines.push((
                    format!("{} ({} particles)", label(report, run), run.cost.particles),
                    t.clone(),
                    v.clone(),
                ));
            }
        }
        let refs: Vec<(&str, &[f64], &[f64])> = lines
            .iter()
            .map(|(n, t, v)| (n.as_str(), t.as_slice(), v.as_slice()))
            .collect();
        let force = ["_Fx", "_Fy", "_Fz"].iter().any(|s| name.ends_with(s));
        let unit = if force {
            "force (N)"
        } else if name.starts_with('H') {
            "height (m)"
        } else {
            "pressure (Pa)"
        };
        plot_series(out.join(format!("series_{name}.svg")), name, unit, &refs)?;
    }
    Ok(())
}

#[derive(Clone, Copy)]
enum Metric {
    Af,
    Pf,
}

impl Metric {
    fn name(self) -> &'static str {
        match self {
            Metric::Af => "A_F",
            Metric::Pf => "P_F",
        }
    }

    fn of(self, g: &GaugeScore) -> f64 {
        self.pick(g.a_f, g.p_f)
    }

    fn pick(self, a_f: f64, p_f: f64) -> f64 {
        match self {
            Metric::Af => a_f,
            Metric::Pf => p_f,
        }
    }
}

/// One panel of a gauge group: a line per gauge (and per scheme and pipeline where the
/// report has several); on the heights panel, the paper's rows averaged over H1-H3.
fn gauge_panel(report: &Report, cost: Cost, metric: Metric, title: &str, gauges: &[&str]) -> Panel {
    let groups = groups(report);
    let mut lines = Vec::new();
    for (color, &gauge) in gauges.iter().enumerate() {
        for (k, group) in groups.iter().enumerate() {
            let points = runs_of(report, group)
                .filter_map(|r| {
                    let g = r.gauges.iter().find(|g| g.gauge == gauge)?;
                    Some((cost.of(r), metric.of(g)))
                })
                .collect::<Vec<_>>();
            if points.is_empty() {
                continue;
            }
            let name = if groups.len() > 1 {
                format!("{gauge} {}", group_name(report, group))
            } else {
                gauge.to_owned()
            };
            lines.push(Line {
                name,
                points,
                color,
                dashed: k > 0,
            });
        }
    }
    let marks = if gauges == HEIGHTS {
        TABLE_1
            .iter()
            .map(|row| {
                let n = row.heights.len() as f64;
                let value = row
                    .heights
                    .iter()
                    .map(|&(a, p)| metric.pick(a, p))
                    .sum::<f64>()
                    / n;
                cost.mark(format!("paper {} (H1-H3)", row.label), row.particles, value)
            })
            .collect()
    } else {
        Vec::new()
    };
    Panel {
        title: title.to_owned(),
        // A_F is read against 1 (over or under); P_F is an error that spans decades.
        log_y: matches!(metric, Metric::Pf),
        x_label: cost.label().to_owned(),
        y_label: metric.name().to_owned(),
        lines,
        marks,
    }
}

/// The summary: per gauge group, mean |A_F - 1| and mean P_F of each run against its
/// cost, a line per scheme and pipeline; the paper's rows marked.
fn summary_panels(report: &Report, cost: Cost) -> Vec<Panel> {
    let groups = groups(report);
    let mut panels = Vec::new();
    for (sets, title) in [
        (&SUMMARY_GROUPS[..1], "water heights H1-H4"),
        (&SUMMARY_GROUPS[1..], "pressures P1-P2"),
    ] {
        for metric in [Metric::Af, Metric::Pf] {
            // |A_F - 1| or P_F of a (mean |A_F - 1|, mean P_F) pair.
            let pick = |(a, p): (f64, f64)| metric.pick(a, p);
            let mut lines = Vec::new();
            for (s, set) in sets.iter().enumerate() {
                for (color, group) in groups.iter().enumerate() {
                    let points = runs_of(report, group)
                        .map(|r| (cost.of(r), pick(mean_errors(r, set.gauges))))
                        .collect();
                    let name = match set.sensor {
                        "" => group_name(report, group),
                        sensor => format!("{} ({sensor})", group_name(report, group)),
                    };
                    // A colour per scheme and pipeline, dashes for the second sensor.
                    lines.push(Line {
                        name,
                        points,
                        color,
                        dashed: s > 0,
                    });
                }
            }
            let marks = if sets.len() == 1 {
                TABLE_1
                    .iter()
                    .map(|row| {
                        let name = format!("paper {} (H1-H3)", row.label);
                        cost.mark(name, row.particles, pick(row.mean_errors()))
                    })
                    .collect()
            } else {
                vec![cost.mark("paper 1M".into(), 1e6, pick(pressure_mean_errors()))]
            };
            let y_label = match metric {
                Metric::Af => "mean |A_F - 1|",
                Metric::Pf => "mean P_F",
            };
            panels.push(Panel {
                title: title.to_owned(),
                log_y: true,
                x_label: cost.label().to_owned(),
                y_label: y_label.to_owned(),
                lines,
                marks,
            });
        }
    }
    panels
}

/// A run's scheme and pipeline.
type Group = (String, String);

/// The (scheme, pipeline) pairs of a report's runs, each once, in the order they ran.
fn groups(report: &Report) -> Vec<Group> {
    let mut out: Vec<Group> = Vec::new();
    for run in &report.runs {
        let g = (run.cost.scheme.clone(), run.cost.backend.clone());
        if !out.contains(&g) {
            out.push(g);
        }
    }
    out
}

/// A group's runs, cheapest first, so a line runs from left to right.
fn runs_of<'a>(report: &'a Report, group: &Group) -> impl Iterator<Item = &'a RunScore> {
    let mut runs: Vec<&RunScore> = report
        .runs
        .iter()
        .filter(|r| r.cost.scheme == group.0 && r.cost.backend == group.1)
        .collect();
    runs.sort_by(|a, b| a.cost.wall_s.total_cmp(&b.cost.wall_s));
    runs.into_iter()
}

/// A group's name: what tells it from the report's other groups.
fn group_name(report: &Report, (scheme, backend): &Group) -> String {
    let groups = groups(report);
    let schemes = groups.iter().any(|g| &g.0 != scheme);
    let pipelines = groups.iter().any(|g| &g.1 != backend);
    match (schemes, pipelines) {
        (true, true) => format!("{scheme} {backend}"),
        (true, false) => scheme.clone(),
        _ => backend.clone(),
    }
}

/// A run's name on a history chart: its dp, and its scheme and pipeline where the
/// report has several.
fn label(report: &Report, run: &RunScore) -> String {
    if groups(report).len() > 1 {
        let group = (run.cost.scheme.clone(), run.cost.backend.clone());
        format!("{} dp {}", group_name(report, &group), run.cost.dp)
    } else {
        format!("dp {}", run.cost.dp)
    }
}
