//! A run's gauges scored against the experiment: A_F and P_F (eqs. 6-7), arrival
//! times, first peaks, each run's cost beside its error (the paper's Table 1), and the
//! charts of the comparison.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::{
    DryLevel, Experiment, amplitude_factor, arrival_time, first_peak, interpolate, phase_factor,
    window,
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
    /// The scene's name: which scheme the run is, where a report compares several.
    #[serde(default)]
    pub scheme: String,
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
        "| scheme | pipeline | dp | particles | wall s | steps | gauge | A_F | P_F | arrival or impact (num / exp) s | first peak (num / exp) |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|---|---|");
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
                "| {} | {} | {} | {} | {:.1} | {} | {} | {:.3} | {:.3} | {arrival} | {first} |",
                run.cost.scheme,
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

/// Gauges a summary error averages over.
pub struct GaugeGroup {
    pub name: &'static str,
    /// Which pressure sensor, for pressures; empty for heights.
    pub sensor: &'static str,
    pub gauges: &'static [&'static str],
}

/// The heights H1-H4, and the pressures the paper's Table 2 scores (P1, P2) with each
/// sensor.
pub const SUMMARY_GROUPS: [GaugeGroup; 3] = [
    GaugeGroup {
        name: "heights H1-H4",
        sensor: "",
        gauges: &["H1", "H2", "H3", "H4"],
    },
    GaugeGroup {
        name: "P1-P2",
        sensor: "eq. 8",
        gauges: &["P1", "P2"],
    },
    GaugeGroup {
        name: "P1-P2",
        sensor: "fluid probe",
        gauges: &["P1_fluid", "P2_fluid"],
    },
];

/// A run's mean |A_F - 1| and mean P_F over `gauges` (those it has); NaN for none.
pub fn mean_errors(run: &RunScore, gauges: &[&str]) -> (f64, f64) {
    super::paper::mean_errors(
        run.gauges
            .iter()
            .filter(|g| gauges.contains(&g.gauge.as_str()))
            .map(|g| (g.a_f, g.p_f)),
    )
}

/// One row per run: what it cost beside one error per gauge group, the table a user
/// reads to choose a scheme and a resolution for a budget.
pub fn summary_table(r: &Report) -> String {
    let mut t = String::new();
    let mut head = String::from("| scheme | pipeline | dp | particles | wall s | steps/s |");
    let mut rule = String::from("|---|---|---|---|---|---|");
    for g in &SUMMARY_GROUPS {
        let name = match g.sensor {
            "" => g.name.to_owned(),
            sensor => format!("{} ({sensor})", g.name),
        };
        let _ = write!(head, " {name} mean abs(A_F - 1) | mean P_F |");
        rule.push_str("---|---|");
    }
    let _ = writeln!(t, "{head}\n{rule}");
    for run in &r.runs {
        let c = &run.cost;
        let _ = write!(
            t,
            "| {} | {} | {} | {} | {:.1} | {:.2} |",
            c.scheme, c.backend, c.dp, c.particles, c.wall_s, c.steps_per_s
        );
        for g in &SUMMARY_GROUPS {
            let (a, p) = mean_errors(run, g.gauges);
            let _ = write!(t, " {a:.3} | {p:.3} |");
        }
        t.push('\n');
    }
    t
}
