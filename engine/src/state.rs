//! Everything a step reads and writes: particles, parameters, the neighbour-list
//! tables, the clock and the run's counters.

use std::fmt;
use std::ops::Range;

use crate::grid::Grid;
use crate::lanes::Lanes;
use crate::params::Params;
use crate::particles::Particles;

#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
pub enum ExclusionReason {
    /// Left the domain box; the position it was found at.
    OutOfDomain([f32; 3]),
    /// Density left [rho_min, rho_max].
    Density(f32),
    /// Position, velocity or density not finite.
    NonFinite,
}

impl ExclusionReason {
    pub fn label(&self) -> &'static str {
        match self {
            ExclusionReason::OutOfDomain(_) => "left the domain",
            ExclusionReason::Density(_) => "density out of range",
            ExclusionReason::NonFinite => "not finite",
        }
    }
}

impl fmt::Display for ExclusionReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExclusionReason::OutOfDomain(p) => {
                write!(f, "left the domain at ({}, {}, {})", p[0], p[1], p[2])
            }
            ExclusionReason::Density(r) => write!(f, "density {r} out of range"),
            ExclusionReason::NonFinite => f.write_str("position, velocity or density not finite"),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct Exclusion {
    pub id: u32,
    pub step: u64,
    pub time: f64,
    pub reason: ExclusionReason,
}

/// Counters gathered over a run, for its summary.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct RunStats {
    /// Interacting pairs over all steps, counted as DualSPHysics does (see `interact`).
    pub pairs: u64,
    pub dt_min: f32,
    pub dt_max: f32,
    /// Steps whose dt was raised to `dt_min`.
    pub clamped_steps: u64,
}

impl Default for RunStats {
    fn default() -> Self {
        RunStats {
            pairs: 0,
            dt_min: f32::INFINITY,
            dt_max: 0.0,
            clamped_steps: 0,
        }
    }
}

#[derive(Clone, Debug)]
pub struct SimState {
    pub params: Params,
    pub grid: Grid,
    pub particles: Particles,
    /// The permutation the sort found: sorted index -> old index.
    pub order: Vec<u32>,
    /// First sorted index of each key; `nkeys + 1` entries, the last is the total.
    pub cell_begin: Vec<u32>,
    pub step: u64,
    pub time: f64,
    pub dt: f32,
    /// Symplectic only: the dt of the next step, the smaller of what this step's two
    /// halves allow (`reduce`); unused by Verlet.
    pub dt_next: f32,
    /// An Euler step every this many steps (N_s).
    pub euler_every: u32,
    /// Pairs counted this step.
    pub pairs: u64,
    pub stats: RunStats,
    pub exclusions: Vec<Exclusion>,
    pub fluid_initial: usize,
    pub max_excluded_fraction: f64,
    pub gauges: GaugeLog,
    /// The lane width of the CPU pair loops (`Lanes::best()` unless the run forces one).
    pub lanes: Lanes,
}

/// The gauges' time series: one row of values per sample time. A run that writes
/// `gauges.csv` moves its rows there at each output (`on_disk`) and keeps only those
/// taken since, so a run of a million steps holds no more than an output interval's
/// rows, and a checkpoint names the file's length instead of copying the series.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct GaugeLog {
    pub names: Vec<String>,
    pub times: Vec<f64>,
    pub rows: Vec<Vec<f32>>,
    /// The rows before `rows`, moved to `gauges.csv` (absent from checkpoints written
    /// before the file was appended to: those hold the whole series).
    #[serde(default)]
    pub on_disk: Option<OnDisk>,
}

/// How much of a gauge series is in `gauges.csv`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct OnDisk {
    pub rows: usize,
    /// The file's length with those rows: a restart cuts the file back to it.
    pub bytes: u64,
}

impl GaugeLog {
    /// One gauge's series (of the rows in memory).
    pub fn series(&self, name: &str) -> Option<Vec<f32>> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    /// Rows taken over the whole run: those on disk and those in memory.
    pub fn total_rows(&self) -> usize {
        self.on_disk.map_or(0, |d| d.rows) + self.rows.len()
    }

    /// Rows before those in memory.
    pub fn rows_on_disk(&self) -> usize {
        self.on_disk.map_or(0, |d| d.rows)
    }

    /// The CSV header line: a `time` column, then one column per gauge.
    pub fn write_header(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        write!(w, "time")?;
        for n in &self.names {
            write!(w, ",{n}")?;
        }
        writeln!(w)
    }

    /// The rows in memory as CSV lines. A value is written as the shortest text that
    /// reads back to the same f32, so the file holds the series exactly.
    pub fn write_rows(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        for (t, row) in self.times.iter().zip(&self.rows) {
            write!(w, "{t:.6}")?;
            for v in row {
                write!(w, ",{v}")?;
            }
            writeln!(w)?;
        }
        Ok(())
    }

    /// The header and the rows in memory.
    pub fn write_csv(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        self.write_header(w)?;
        self.write_rows(w)
    }

    /// Forgets the rows in memory, now `on_disk` as the file of `bytes` holds them.
    pub fn moved_to_disk(&mut self, bytes: u64) {
        let rows = self.total_rows();
        self.on_disk = Some(OnDisk { rows, bytes });
        self.times.clear();
        self.rows.clear();
    }
}

impl SimState {
    /// Sorted indices of the boundary particles (valid after `tabulate`).
    pub fn boundary_range(&self) -> Range<usize> {
        0..self.cell_begin[self.grid.ncells() as usize] as usize
    }

    /// Sorted indices of the fluid particles (valid after `tabulate`).
    pub fn fluid_range(&self) -> Range<usize> {
        let n = self.grid.ncells() as usize;
        self.cell_begin[n] as usize..self.cell_begin[2 * n] as usize
    }

    /// Verlet's two chains are recoupled by an Euler step every N_s steps. Step 0 is one
    /// too: there is no state n-1 yet (DualSPHysics takes v^{-1} = v^0 and so doubles the
    /// first step's acceleration; we do not).
    pub fn is_euler_step(&self) -> bool {
        self.step.is_multiple_of(self.euler_every as u64)
    }

    pub fn advance(&mut self) {
        self.stats.pairs += self.pairs;
        self.pairs = 0;
        self.time += self.dt as f64;
        self.step += 1;
    }
}
