//! The end-of-run report: what a run cost and what it did, as text and as JSON.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::time::Duration;

use serde::Serialize;
use sluice_profiling::{Profile, shares};

use crate::scene::Scene;
use crate::simulation::Simulation;

/// The step and pair counts at which timing began: after a restart's checkpoint and
/// any warm-up.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counted {
    pub steps: u64,
    pub pairs: u64,
    /// The step this process began at: 0, or a restart's.
    pub first: u64,
}

/// Peak resident memory of this process in bytes (Linux: VmHWM), if the OS tells.
pub fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[derive(Serialize)]
pub struct Share {
    pub name: String,
    pub seconds: f64,
    pub percent: f64,
}

/// One rank's part of a distributed run: what it held at the end, and how its time
/// went. A rank that waits in the comm systems for the others is the one with less
/// work: the spread of `busy_s` over the ranks is the run's load imbalance.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct RankShare {
    pub fluid: usize,
    pub boundary: usize,
    /// Seconds in every system outside the comm category.
    pub busy_s: f64,
    /// Seconds in the comm systems: the exchanges and the reductions, waits included.
    pub comm_s: f64,
}

/// The end-of-run report.
#[derive(Serialize)]
pub struct Summary {
    pub scene: String,
    pub dimension: u32,
    pub dp: f32,
    pub fluid: usize,
    pub boundary: usize,
    pub threads: usize,
    /// The lane width of the CPU pair loops: results depend on it, not on `threads`.
    pub lanes: crate::Lanes,
    /// Timed steps, after `warmup_steps`.
    pub steps: u64,
    pub warmup_steps: u64,
    /// The step the run began at: 0, or the step of the checkpoint it restarted from.
    pub first_step: u64,
    pub simulated_s: f64,
    pub wall_s: f64,
    pub steps_per_s: f64,
    /// Pairs closer than 2h per step, averaged, over every sweep of the step.
    pub pairs_per_step: f64,
    /// Interaction sweeps a step (`interact` stages): 1 with Verlet, 2 with Symplectic.
    pub sweeps_per_step: usize,
    /// Particle interactions per second (DualSPHysics' count).
    pub pips: f64,
    pub dt_min: f32,
    pub dt_max: f32,
    pub clamped_steps: u64,
    pub excluded: usize,
    pub excluded_by_reason: BTreeMap<String, usize>,
    /// The first exclusions, for the reader: (id, time, reason).
    pub first_exclusions: Vec<(u32, f64, String)>,
    pub categories: Vec<Share>,
    pub systems: Vec<Share>,
    /// GPU time (timestamp queries) of the systems that ran on the GPU, by category and
    /// by system; empty without GPU systems or timestamps.
    pub gpu_categories: Vec<Share>,
    pub gpu_systems: Vec<Share>,
    pub peak_rss_bytes: Option<u64>,
    pub bytes_per_particle: Option<f64>,
    /// Each rank's share of a distributed run, in rank order; empty in one process.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub ranks: Vec<RankShare>,
}

impl Summary {
    pub fn new(
        scene: &Scene,
        sim: &Simulation,
        fluid: usize,
        boundary: usize,
        wall: Duration,
        profile: &Profile,
        from: Counted,
    ) -> Summary {
        let s = &sim.state;
        let steps = s.step - from.steps;
        let pairs = s.stats.pairs - from.pairs;
        let wall_s = wall.as_secs_f64();
        let mut by_reason = BTreeMap::new();
        for e in &s.exclusions {
            *by_reason.entry(e.reason.label().to_owned()).or_insert(0) += 1;
        }
        let to_shares = |v: Vec<(String, Duration)>| {
            shares(&v)
                .into_iter()
                .map(|(name, seconds, percent)| Share {
                    name,
                    seconds,
                    percent,
                })
                .collect()
        };
        let rows = profile.rows();
        let peak = peak_rss();
        Summary {
            scene: scene.name.clone(),
            dimension: scene.dimension,
            dp: s.params.dp,
            fluid,
            boundary,
            threads: rayon::current_num_threads(),
            lanes: s.lanes,
            steps,
            warmup_steps: from.steps - from.first,
            first_step: from.first,
            simulated_s: s.time,
            wall_s,
            steps_per_s: steps as f64 / wall_s,
            pairs_per_step: pairs as f64 / steps.max(1) as f64,
            sweeps_per_step: sim
                .pipeline
                .stages()
                .iter()
                .filter(|st| st.system.info().name == "interact")
                .count(),
            pips: pairs as f64 / wall_s,
            dt_min: s.stats.dt_min,
            dt_max: s.stats.dt_max,
            clamped_steps: s.stats.clamped_steps,
            excluded: s.exclusions.len(),
            excluded_by_reason: by_reason,
            first_exclusions: s
                .exclusions
                .iter()
                .take(5)
                .map(|e| (e.id, e.time, e.reason.to_string()))
                .collect(),
            categories: to_shares(profile.by_category()),
            systems: to_shares(rows.iter().map(|r| (r.name.to_owned(), r.total)).collect()),
            gpu_categories: to_shares(profile.gpu_by_category()),
            gpu_systems: to_shares(
                rows.iter()
                    .filter_map(|r| r.gpu.map(|g| (r.name.to_owned(), g)))
                    .collect(),
            ),
            peak_rss_bytes: peak,
            bytes_per_particle: peak.map(|b| b as f64 / (fluid + boundary) as f64),
            ranks: Vec::new(),
        }
    }

    /// This process's own share: its live particles by kind, and its time in and out of
    /// the comm systems.
    pub fn own_share(&self, sim: &Simulation) -> RankShare {
        let kind = &sim.state.particles.kind;
        let count = |k: crate::Kind| kind.iter().filter(|&&x| x == k).count();
        let comm = self
            .categories
            .iter()
            .filter(|c| c.name == "comm")
            .map(|c| c.seconds)
            .sum::<f64>();
        let all: f64 = self.categories.iter().map(|c| c.seconds).sum();
        RankShare {
            fluid: count(crate::Kind::FLUID),
            boundary: count(crate::Kind::BOUNDARY),
            busy_s: all - comm,
            comm_s: comm,
        }
    }

    pub fn to_text(&self) -> String {
        let mut t = String::new();
        let _ = writeln!(
            t,
            "run summary: {} ({}D), dp = {}",
            self.scene, self.dimension, self.dp
        );
        let _ = writeln!(
            t,
            "  particles   {} fluid + {} boundary = {}",
            self.fluid,
            self.boundary,
            self.fluid + self.boundary
        );
        let _ = writeln!(
            t,
            "  steps       {} over {:.4} s simulated in {:.2} s wall ({} threads, {} lanes){}",
            self.steps,
            self.simulated_s,
            self.wall_s,
            self.threads,
            self.lanes,
            match (self.first_step, self.warmup_steps) {
                (0, 0) => String::new(),
                (0, w) => format!(", after {w} warm-up steps"),
                (f, 0) => format!(", restarted at step {f}"),
                (f, w) => format!(", restarted at step {f}, after {w} warm-up steps"),
            }
        );
        let _ = writeln!(
            t,
            "  speed       {:.2} steps/s, {:.3e} PIPS ({:.0} pairs/step, {} {} a step)",
            self.steps_per_s,
            self.pips,
            self.pairs_per_step,
            self.sweeps_per_step,
            if self.sweeps_per_step == 1 {
                "sweep"
            } else {
                "sweeps"
            }
        );
        let _ = writeln!(
            t,
            "  dt          min {:.3e} s, max {:.3e} s, {} clamped steps",
            self.dt_min, self.dt_max, self.clamped_steps
        );
        let _ = write!(t, "  excluded    {}", self.excluded);
        for (reason, n) in &self.excluded_by_reason {
            let _ = write!(t, ", {n} {reason}");
        }
        let _ = writeln!(t);
        for (id, time, reason) in &self.first_exclusions {
            let _ = writeln!(
                t,
                "              particle {id} at t = {time:.4} s: {reason}"
            );
        }
        let _ = write!(t, "  time split ");
        for c in &self.categories {
            let _ = write!(t, " {} {:.1}%", c.name, c.percent);
        }
        let _ = writeln!(t);
        let _ = write!(t, "  systems    ");
        for c in &self.systems {
            let _ = write!(t, " {} {:.1}%", c.name, c.percent);
        }
        let _ = writeln!(t);
        if !self.gpu_systems.is_empty() {
            let _ = write!(t, "  gpu time   ");
            for c in &self.gpu_categories {
                let _ = write!(t, " {} {:.3} s ({:.1}%)", c.name, c.seconds, c.percent);
            }
            let _ = write!(t, ";");
            for c in &self.gpu_systems {
                let _ = write!(t, " {} {:.1}%", c.name, c.percent);
            }
            let _ = writeln!(t);
        }
        if let Some(busy) = self.ranks.iter().map(|r| r.busy_s).reduce(f64::max) {
            let mean = self.ranks.iter().map(|r| r.busy_s).sum::<f64>() / self.ranks.len() as f64;
            let _ = writeln!(
                t,
                "  ranks       busiest {:.1}% over the mean (busy: time outside comm)",
                100.0 * (busy / mean.max(f64::MIN_POSITIVE) - 1.0)
            );
            for (r, share) in self.ranks.iter().enumerate() {
                let _ = writeln!(
                    t,
                    "              rank {r}: {} fluid + {} boundary, busy {:.2} s, comm {:.2} s",
                    share.fluid, share.boundary, share.busy_s, share.comm_s
                );
            }
        }
        if let (Some(b), Some(per)) = (self.peak_rss_bytes, self.bytes_per_particle) {
            let _ = write!(
                t,
                "  memory      peak {:.1} MB, {:.0} bytes/particle",
                b as f64 / 1e6,
                per
            );
        }
        t
    }
}
