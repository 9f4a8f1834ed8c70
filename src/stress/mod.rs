//! `sluice stress`: the stability suite (`sluice_systems::stress`) from the command
//! line.

mod command;

pub use command::stress;
