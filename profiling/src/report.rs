use std::fmt::Write;

use serde::{Deserialize, Serialize};

use crate::profile::Profile;
use crate::stats::Stats;

/// The category of the output written between steps: its rows lie outside the steps.
pub const OUTPUT: &str = "output";

/// Categories in the order reports list them; any other follows in first-seen order.
const ORDER: &[&str] = &["NL", "PI", "SU", "comm", "transfer", OUTPUT];

/// What the run was: filled by the caller, which knows the scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneFigures {
    pub name: String,
    pub file: String,
    pub dimension: u32,
    pub dp: f64,
    pub h: f64,
    pub fluid: u64,
    pub boundary: u64,
    pub particles: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adapter {
    pub name: String,
    pub backend: String,
    pub device_type: String,
    pub driver: String,
    /// Whether GPU systems were timed by timestamp queries.
    pub timestamps: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Machine {
    pub os: String,
    pub arch: String,
    pub cpu: String,
    pub cores: usize,
    /// Worker threads of the run.
    pub threads: usize,
    pub adapter: Option<Adapter>,
}

impl Machine {
    /// This machine, as the OS describes it.
    pub fn this(threads: usize, adapter: Option<Adapter>) -> Machine {
        Machine {
            os: std::env::consts::OS.to_owned(),
            arch: std::env::consts::ARCH.to_owned(),
            cpu: cpu_model().unwrap_or_else(|| "unknown".to_owned()),
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            threads,
            adapter,
        }
    }
}

fn cpu_model() -> Option<String> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    text.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_owned())
}

/// How fast a run went: what `profile.json`'s run, a run's `--json` summary and a
/// bench case all report, under the same names.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Throughput {
    /// Timed steps (after any warm-up).
    pub steps: u64,
    pub warmup_steps: u64,
    pub wall_s: f64,
    pub steps_per_s: f64,
    pub pairs_per_step: f64,
    /// Particle interactions per second (DualSPHysics' count).
    pub pips: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunFigures {
    #[serde(flatten)]
    pub rate: Throughput,
    pub simulated_s: f64,
}

/// Where a category's or a system's time went, per step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Host time per step.
    pub host: Stats,
    /// Percent of the timed wall (steps plus the output between them).
    pub share_pct: f64,
    /// GPU time per step of its GPU passes, where timestamps exist.
    pub gpu: Option<Stats>,
    /// Percent of all GPU time.
    pub gpu_share_pct: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategoryRow {
    pub name: String,
    #[serde(flatten)]
    pub time: Timing,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SystemRow {
    pub name: String,
    pub category: String,
    /// `cpu` or `gpu` for a system; `host` for transfers and output.
    pub backend: String,
    /// Times it ran.
    pub runs: u64,
    #[serde(flatten)]
    pub time: Timing,
}

/// A profiled run, as `profile.json` holds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub sluice_version: String,
    pub scene: SceneFigures,
    pub machine: Machine,
    pub run: RunFigures,
    /// Wall time of each whole step.
    pub step: Stats,
    /// GPU `queue.submit`s per step (one, for an all-GPU step that excludes nothing);
    /// absent for a run that submitted nothing.
    #[serde(default)]
    pub submits_per_step: Option<f64>,
    /// How the GPU's gauge samples came back; absent for a run with none.
    #[serde(default)]
    pub gauge_batches: Option<GaugeBatches>,
    pub categories: Vec<CategoryRow>,
    pub systems: Vec<SystemRow>,
}

/// The gauge samples a GPU probe read back in batches, over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GaugeBatches {
    /// Batches read back: one each time a batch filled, and one at each output.
    pub count: u64,
    /// Samples in them.
    pub rows: u64,
    /// `queue.submit`s the read-backs added (in steps or not); a batch filled in a step
    /// rides on the step's own submit and wait.
    pub submits: u64,
}

fn rank(category: &str) -> usize {
    ORDER
        .iter()
        .position(|c| *c == category)
        .unwrap_or(ORDER.len())
}

impl Report {
    /// The report of `profile`; `backend_of` gives a system's backend by name (`None`
    /// for a span that is not a system).
    pub fn new(
        profile: &Profile,
        scene: SceneFigures,
        machine: Machine,
        run: RunFigures,
        backend_of: impl Fn(&str) -> Option<String>,
    ) -> Report {
        let inner = profile.lock();
        let step = Stats::of(&inner.steps);
        let submits_per_step =
            (inner.submits > 0).then(|| inner.submits as f64 / inner.steps.len().max(1) as f64);
        let gauge_batches = (inner.gauges.count > 0).then_some(inner.gauges);
        let output: f64 = inner
            .rows
            .iter()
            .filter(|r| r.category == OUTPUT)
            .map(|r| r.total.as_secs_f64())
            .sum();
        let wall = step.total_s + output;
        let gpu_all: f64 = inner
            .rows
            .iter()
            .filter_map(|r| r.gpu)
            .map(|g| g.as_secs_f64())
            .sum();
        let pct = |s: f64, of: f64| if of > 0.0 { 100.0 * s / of } else { 0.0 };
        let systems = inner
            .rows
            .iter()
            .map(|r| {
                let gpu = r.gpu_stats();
                SystemRow {
                    name: r.name.to_owned(),
                    category: r.category.clone(),
                    backend: backend_of(r.name).unwrap_or_else(|| "host".to_owned()),
                    runs: r.count,
                    time: Timing {
                        host: r.stats(),
                        share_pct: pct(r.total.as_secs_f64(), wall),
                        gpu_share_pct: gpu.as_ref().map(|g| pct(g.total_s, gpu_all)),
                        gpu,
                    },
                }
            })
            .collect();
        let mut categories: Vec<CategoryRow> = inner
            .categories
            .iter()
            .map(|c| {
                let host = Stats::of(&c.host);
                let gpu = (!c.gpu.is_empty()).then(|| Stats::of(&c.gpu));
                CategoryRow {
                    name: c.name.clone(),
                    time: Timing {
                        share_pct: pct(host.total_s, wall),
                        gpu_share_pct: gpu.as_ref().map(|g| pct(g.total_s, gpu_all)),
                        host,
                        gpu,
                    },
                }
            })
            .collect();
        categories.sort_by_key(|c| rank(&c.name));
        Report {
            sluice_version: env!("CARGO_PKG_VERSION").to_owned(),
            scene,
            machine,
            run,
            step,
            submits_per_step,
            gauge_batches,
            categories,
            systems,
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report serialises")
    }

    pub fn from_json(text: &str) -> Result<Report, serde_json::Error> {
        serde_json::from_str(text)
    }

    pub fn system(&self, name: &str) -> Option<&SystemRow> {
        self.systems.iter().find(|s| s.name == name)
    }

    /// The same figures as tables, for a person.
    pub fn to_markdown(&self) -> String {
        let mut t = String::new();
        let s = &self.scene;
        let r = &self.run;
        let m = &self.machine;
        let _ = writeln!(t, "# Profile: {} ({}D)\n", s.name, s.dimension);
        let _ = writeln!(
            t,
            "- scene: `{}`, dp = {} m, h = {:.6} m",
            s.file, s.dp, s.h
        );
        let _ = writeln!(
            t,
            "- particles: {} fluid + {} boundary = {}",
            s.fluid, s.boundary, s.particles
        );
        let _ = writeln!(
            t,
            "- machine: {} ({} cores, {} threads), {} {}",
            m.cpu, m.cores, m.threads, m.os, m.arch
        );
        if let Some(a) = &m.adapter {
            let _ = writeln!(
                t,
                "- GPU: {} ({}, {}, driver {}), timestamps {}",
                a.name,
                a.backend,
                a.device_type,
                a.driver,
                if a.timestamps { "on" } else { "off" }
            );
        }
        let _ = writeln!(
            t,
            "- run: {} steps after {} warm-up, {:.4} s simulated in {:.2} s wall: {:.2} steps/s, {:.3e} PIPS ({:.0} pairs/step)",
            r.rate.steps,
            r.rate.warmup_steps,
            r.simulated_s,
            r.rate.wall_s,
            r.rate.steps_per_s,
            r.rate.pips,
            r.rate.pairs_per_step
        );
        let ms = |x: f64| x * 1e3;
        let _ = writeln!(
            t,
            "- step: mean {:.3} ms, median {:.3} ms, p95 {:.3} ms, max {:.3} ms\n",
            ms(self.step.mean_s),
            ms(self.step.median_s),
            ms(self.step.p95_s),
            ms(self.step.max_s)
        );
        let _ = writeln!(t, "## By category\n");
        let _ = writeln!(
            t,
            "| category | total s | share | mean ms/step | median ms | p95 ms | GPU mean ms | GPU share |"
        );
        let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
        for c in &self.categories {
            let _ = writeln!(t, "| {} | {} |", c.name, c.time.cells());
        }
        let _ = writeln!(t, "\n## By system\n");
        let _ = writeln!(
            t,
            "| system | category | backend | runs | total s | share | mean ms | median ms | p95 ms | GPU mean ms | GPU share |"
        );
        let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|---|---|");
        for x in &self.systems {
            let _ = writeln!(
                t,
                "| {} | {} | {} | {} | {} |",
                x.name,
                x.category,
                x.backend,
                x.runs,
                x.time.cells()
            );
        }
        t
    }
}

impl Timing {
    /// Its cells of a markdown table: total s, share, mean, median and p95 ms, GPU mean
    /// ms and GPU share.
    fn cells(&self) -> String {
        let ms = |x: f64| x * 1e3;
        let h = &self.host;
        let gpu = match (&self.gpu, self.gpu_share_pct) {
            (Some(g), Some(p)) => format!("{:.3} | {:.1}%", ms(g.mean_s), p),
            _ => "- | -".to_owned(),
        };
        format!(
            "{:.3} | {:.1}% | {:.3} | {:.3} | {:.3} | {gpu}",
            h.total_s,
            self.share_pct,
            ms(h.mean_s),
            ms(h.median_s),
            ms(h.p95_s)
        )
    }
}
