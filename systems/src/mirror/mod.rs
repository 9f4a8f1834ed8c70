//! See `system.rs` for what the system is, `cpu.rs` for its CPU twin and `gpu.rs`
//! for its GPU twin (`shaders/mirror.wgsl`); `lanes.rs` for the vectorised CPU loop.

mod cpu;
mod gpu;
mod lanes;
mod system;

pub use cpu::*;
pub use gpu::*;
pub use system::*;
