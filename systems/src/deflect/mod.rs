//! See `system.rs` for what the system is, `cpu.rs` for its CPU twin and `gpu.rs`
//! for its GPU twin (`shaders/deflect.wgsl`).

mod cpu;
mod gpu;
mod system;

pub use cpu::*;
pub use gpu::*;
pub use system::*;
