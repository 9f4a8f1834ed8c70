//! Scoring a run against a measured experiment (`sluice validate`): load the SPHERIC
//! Test 2 dam break, score a run's gauges against it (the paper's A_F and P_F) and draw
//! the comparison.

mod experiment;
mod metrics;
mod plot;
mod scoring;

pub use experiment::{Experiment, ExperimentError};
pub use metrics::{
    DryLevel, amplitude_factor, arrival_time, first_peak, interpolate, phase_factor, window,
};
pub use plot::{PlotError, plot_scatter, plot_series};
pub use scoring::{
    GaugeScore, Peak, Report, RunCost, RunScore, Series, draw_charts, measured_name, score, table,
};
