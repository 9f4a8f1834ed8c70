//! See `system.rs` for what the system is, `cpu.rs` for its CPU twin and `gpu.rs`
//! for its GPU twin (`shaders/interact.wgsl`); `diffusion.rs` for the pairs each
//! density-diffusion variant takes; `lanes.rs` for the
//! vectorised CPU loop.

mod cpu;
mod diffusion;
mod gpu;
mod lanes;
mod system;

pub use cpu::*;
pub use diffusion::*;
pub use gpu::*;
pub use system::*;
