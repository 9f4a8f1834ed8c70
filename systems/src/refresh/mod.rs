//! See `system.rs` for what the system is and its CPU twin, `gpu.rs` for its GPU twin
//! (`shaders/refresh.wgsl`).

mod gpu;
mod system;

pub use gpu::*;
pub use system::*;
