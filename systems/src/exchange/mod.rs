//! See `system.rs` for what the system is and its CPU twin, `gpu.rs` for its GPU twin
//! (`shaders/exchange.wgsl`, with the passes it shares with `migrate` in
//! `crate::pick`).

mod gpu;
mod system;

pub use gpu::*;
pub use system::*;
