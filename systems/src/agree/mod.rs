//! See `system.rs`: a comm system, host work between ranks, with no GPU twin (it
//! agrees on one dt: two numbers).

mod system;

pub use system::*;
