//! See `system.rs`: a comm system, host work between ranks; its GPU twin moves the
//! columns through the host only when it cuts again (no shader: it computes nothing).

mod system;

pub use system::*;
