//! Comparing simulated gauges with the measured SPHERIC Test 2 dam break: load the
//! experiment, score a run against it (the paper's A_F and P_F) and draw the comparison.

pub mod experiment;
pub mod metrics;
pub mod plot;

pub use experiment::Experiment;
pub use metrics::{
    DryLevel, amplitude_factor, arrival_time, first_peak, interpolate, phase_factor, window,
};
pub use plot::{PlotError, plot_scatter, plot_series};
