//! See `system.rs` for what the system is and its CPU twin, `gpu.rs` for its GPU twin
//! (`shaders/migrate.wgsl`, with the passes it shares with `exchange` in
//! `crate::pick`).

mod gpu;
mod system;

pub use gpu::*;
pub use system::*;
