//! See `system.rs`: a comm system, host work between ranks (no GPU twin yet: a
//! distributed run is on the CPU).

mod system;

pub use system::*;
