//! Scoring a run against a measured experiment (`sluice validate`): load the SPHERIC
//! Test 2 dam break, score a run's gauges against it (the paper's A_F and P_F) and draw
//! the comparison.

mod charts;
mod experiment;
mod metrics;
mod panels;
mod paper;
mod plot;
mod scoring;

pub use charts::draw_charts;
pub use experiment::{Experiment, ExperimentError};
pub use metrics::{
    DryLevel, amplitude_factor, arrival_time, first_peak, interpolate, phase_factor, window,
};
pub use panels::{Line, Mark, Panel, plot_panels};
pub use paper::{PaperRow, TABLE_1, TABLE_2_1M};
pub use plot::{PlotError, plot_scatter, plot_series};
pub use scoring::{
    GaugeGroup, GaugeScore, Peak, Report, RunCost, RunScore, SUMMARY_GROUPS, Series, mean_errors,
    measured_name, score, summary_table, table,
};
