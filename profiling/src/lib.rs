//! Where a run's time goes: a tracing layer that times every span carrying a
//! `category` field (the systems' spans, opened by the executor, and the transfers and
//! output around them) per step, and the reports made from its figures.

mod chart;
mod diff;
mod layer;
mod profile;
mod report;
mod stats;
mod trace;

pub mod bench;
pub mod score;

pub use chart::{breakdown_svg, systems_svg};
pub use diff::diff_table;
pub use layer::{GAUGE_BATCH_TARGET, GPU_SUBMIT_TARGET, GPU_TIME_TARGET, ProfileLayer, STEP_SPAN};
pub use profile::{Profile, Row, shares};
pub use report::{
    Adapter, CategoryRow, GaugeBatches, Machine, Report, RunFigures, SceneFigures, SystemRow,
    Throughput, Timing,
};
pub use stats::{Samples, Stats};
