//! A run's gauges scored against the experiment: A_F and P_F (eqs. 6-7), arrival
//! times, first peaks, each run's cost beside its error (the paper's Table 1), and the
//! charts of the comparison.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{
    DryLevel, Experiment, PlotError, amplitude_factor, arrival_time, first_peak, interpolate,
    phase_factor, plot_scatter, plot_series, window,
};

/// Water must rise this much above the dry reading to count as arrived (SOURCE.md).
const ARRIVAL_RISE: f64 = 0.005;
/// A pressure sensor is hit once it reads above this (SOURCE.md: "over 100 Pa").
const IMPACT_PA: f64 = 100.0;
/// The first peak is the maximum over this long after the impact.
const PEAK_WINDOW_S: f64 = 0.05;

/// What a run cost, as the score reports it beside its error.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct RunCost {
    /// The pipeline it ran on (`cpu`, `gpu`, `gpu,interact=cpu`...).
    pub backend: String,
    pub dp: f32,
    pub fluid: usize,
    pub particles: usize,
    pub steps: u64,
    pub wall_s: f64,
    pub steps_per_s: f64,
}

/// A run's gauges: a name per column, a time per row.
#[derive(Clone, Copy)]
pub struct Series<'a> {
    pub names: &'a [String],
    pub times: &'a [f64],
    pub rows: &'a [Vec<f32>],
}

/// (time s, value Pa).
pub type Peak = (f64, f64);

#[derive(Clone, Debug, Serialize)]
pub struct GaugeScore {
    pub gauge: String,
    /// The experiment's column it is compared with.
    pub measured: String,
    pub a_f: f64,
    pub p_f: f64,
    /// Height gauges: when water arrives (numerical, measured).
    pub arrival: Option<(Option<f64>, Option<f64>)>,
    /// Pressure gauges: when it first reads over 100 Pa (numerical, measured).
    pub impact: Option<(Option<f64>, Option<f64>)>,
    /// Pressure gauges: time and value of the first peak (numerical, measured).
    pub first_peak: Option<(Option<Peak>, Option<Peak>)>,
}

#[derive(Clone, Debug, Serialize)]
pub struct RunScore {
    #[serde(flatten)]
    pub cost: RunCost,
    pub gauges: Vec<GaugeScore>,
    /// The run's gauge series, for the plots (not serialised: gauges.csv has them).
    #[serde(skip)]
    pub series: Vec<(String, Vec<f64>, Vec<f64>)>,
}

#[derive(Debug, Serialize)]
pub struct Report {
    pub scene: String,
    pub experiment: String,
    pub window: (f64, f64),
    pub runs: Vec<RunScore>,
}

/// The experiment's column for a gauge: `P1_fluid` is compared with `P1` too.
pub fn measured_name(gauge: &str) -> &str {
    gauge.strip_suffix("_fluid").unwrap_or(gauge)
}

pub fn score(cost: RunCost, gauges: Series, exp: &Experiment, (lo, hi): (f64, f64)) -> RunScore {
    let log = gauges;
    let t_all: Vec<f64> = log.times.to_vec();
    let range = window(&t_all, lo, hi);
    let t = &t_all[range.clone()];
    let mut gauges = Vec::new();
    let mut series = Vec::new();
    for (i, name) in log.names.iter().enumerate() {
        let num_all: Vec<f64> = log.rows.iter().map(|r| r[i] as f64).collect();
        series.push((name.clone(), t_all.clone(), num_all.clone()));
        let measured = measured_name(name);
        let Some(exp_signal) = exp.signal(measured) else {
            continue;
        };
        let num = &num_all[range.clone()];
        let exp_on_num = interpolate(&exp.time, exp_signal, t);
        let is_height = name.starts_with('H');
        let arrival = is_height.then(|| {
            (
                arrival_time(
                    &t_all,
                    &num_all,
                    DryLevel::Baseline(num_all[0]),
                    ARRIVAL_RISE,
                ),
                arrival_time(
                    &exp.time,
                    exp_signal,
                    DryLevel::MedianOfFirst(100),
                    ARRIVAL_RISE,
                ),
            )
        });
        let impact = (!is_height).then(|| {
            (
                arrival_time(&t_all, &num_all, DryLevel::Baseline(0.0), IMPACT_PA),
                arrival_time(&exp.time, exp_signal, DryLevel::Baseline(0.0), IMPACT_PA),
            )
        });
        let peak = (!is_height).then(|| {
            (
                first_peak(&t_all, &num_all, IMPACT_PA, PEAK_WINDOW_S),
                first_peak(&exp.time, exp_signal, IMPACT_PA, PEAK_WINDOW_S),
            )
        });
        gauges.push(GaugeScore {
            gauge: name.clone(),
            measured: measured.to_owned(),
            a_f: amplitude_factor(num, &exp_on_num),
            p_f: phase_factor(num, &exp_on_num),
            arrival,
            impact,
            first_peak: peak,
        });
    }
    RunScore {
        cost,
        gauges,
        series,
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.3}"))
}

fn peak(v: Option<(f64, f64)>) -> String {
    v.map_or("-".into(), |(t, p)| format!("{:.0} Pa at {t:.3} s", p))
}

/// The paper's Table 1, with the cost of each run beside its error.
pub fn table(r: &Report) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} against {}, window {}-{} s\n",
        r.scene, r.experiment, r.window.0, r.window.1
    );
    let _ = writeln!(
        t,
        "| pipeline | dp | particles | wall s | steps | gauge | A_F | P_F | arrival or impact (num / exp) s | first peak (num / exp) |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|---|");
    for run in &r.runs {
        for g in &run.gauges {
            let arrival = g
                .arrival
                .or(g.impact)
                .map_or("".into(), |(n, e)| format!("{} / {}", opt(n), opt(e)));
            let first = g
                .first_peak
                .map_or("".into(), |(n, e)| format!("{} / {}", peak(n), peak(e)));
            let _ = writeln!(
                t,
                "| {} | {} | {} | {:.1} | {} | {} | {:.3} | {:.3} | {arrival} | {first} |",
                run.cost.backend,
                run.cost.dp,
                run.cost.particles,
                run.cost.wall_s,
                run.cost.steps,
                g.gauge,
                g.a_f,
                g.p_f
            );
        }
    }
    t
}

/// The pipelines of a report's runs, each once, in the order they ran.
fn pipelines(report: &Report) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for run in &report.runs {
        if !out.contains(&run.cost.backend) {
            out.push(run.cost.backend.clone());
        }
    }
    out
}

/// A run's name on a chart: its dp, and its pipeline where the report has several.
fn label(report: &Report, run: &RunScore) -> String {
    if pipelines(report).len() > 1 {
        format!("{} dp {}", run.cost.backend, run.cost.dp)
    } else {
        format!("dp {}", run.cost.dp)
    }
}

/// The charts of a report: per gauge, the measured signal and every run (Figures 7-8);
/// A_F and P_F of every gauge against wall time and particles.
pub fn draw_charts(out: &Path, report: &Report, exp: &Experiment) -> Result<(), PlotError> {
    // Per gauge: the measured signal and every run on one chart (Figures 7-8).
    let Some(first) = report.runs.first() else {
        return Ok(());
    };
    let (lo, hi) = report.window;
    let exp_range = window(&exp.time, lo, hi);
    for (name, _, _) in &first.series {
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
        let unit = if name.starts_with('H') {
            "height (m)"
        } else {
            "pressure (Pa)"
        };
        plot_series(out.join(format!("series_{name}.svg")), name, unit, &refs)?;
    }

    // Error against cost: A_F and P_F of every gauge against wall time and particles.
    type Pick = fn(&RunScore, &GaugeScore) -> (f64, f64);
    let charts: [(&str, &str, &str, Pick); 4] = [
        ("af_vs_wall.svg", "wall time (s)", "A_F", |r, g| {
            (r.cost.wall_s, g.a_f)
        }),
        ("pf_vs_wall.svg", "wall time (s)", "P_F", |r, g| {
            (r.cost.wall_s, g.p_f)
        }),
        ("af_vs_particles.svg", "particles", "A_F", |r, g| {
            (r.cost.particles as f64, g.a_f)
        }),
        ("pf_vs_particles.svg", "particles", "P_F", |r, g| {
            (r.cost.particles as f64, g.p_f)
        }),
    ];
    let pipelines = pipelines(report);
    for (file, x, y, pick) in charts {
        let mut points: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for g in &first.gauges {
            for backend in &pipelines {
                let pts = report
                    .runs
                    .iter()
                    .filter(|r| &r.cost.backend == backend)
                    .filter_map(|r| {
                        r.gauges
                            .iter()
                            .find(|h| h.gauge == g.gauge)
                            .map(|h| pick(r, h))
                    })
                    .collect();
                let name = if pipelines.len() > 1 {
                    format!("{} {backend}", g.gauge)
                } else {
                    g.gauge.clone()
                };
                points.push((name, pts));
            }
        }
        let refs: Vec<(&str, &[(f64, f64)])> = points
            .iter()
            .map(|(n, p)| (n.as_str(), p.as_slice()))
            .collect();
        plot_scatter(
            out.join(file),
            &format!("{y} against {x}"),
            x,
            y,
            true,
            &refs,
        )?;
    }
    Ok(())
}
