//! The GPU side: the wgpu device, the shaders (with their includes expanded) and the
//! buffer transfers the GPU twins of the systems use.

mod columns;
mod context;
mod kernel;
mod shader;
mod timer;
mod transfer;

pub use columns::{GpuColumns, StepCounters};
pub use context::{GpuContext, GpuError};
pub use kernel::{Kernel, WORKGROUP};
pub use shader::{SHADERS, source};
pub use timer::Timer;
pub use transfer::{download, storage, uniform};
