//! See `system.rs` for what the system is and `cpu.rs` for its CPU twin.

mod cpu;
mod system;

pub use cpu::*;
pub use system::*;
