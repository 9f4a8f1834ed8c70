//! See `system.rs`: a comm system, host work between ranks, with no GPU twin (it
//! sums the gauges' partial sums).

mod system;

pub use system::*;
