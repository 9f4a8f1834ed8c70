//! `sluice stress`: the stability suite of `scenes/stress/suite.ron`, each case a scene
//! with an expected outcome (see `manifest.rs`).

mod checks;
mod command;
mod expect;
mod inject;
mod manifest;
mod measure;
mod outputs;
mod report;
mod runner;

pub use command::stress;
