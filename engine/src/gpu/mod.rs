//! The GPU side: the wgpu device, the shaders (with their includes expanded) and the
//! buffer transfers the GPU twins of the systems use.

mod binding;
mod columns;
mod constant;
mod context;
mod kernel;
mod layout;
mod recording;
mod shader;
mod slots;
mod timer;
mod transfer;
mod uniforms;

pub use binding::{Access, Binding};
pub use columns::{GpuColumns, StepCounters, StepReadback};
pub use constant::{CONSTANTS, Constant};
pub use context::{GpuContext, GpuError};
pub use kernel::{Kernel, WORKGROUP};
pub use layout::Layout;
pub use recording::Recording;
pub use shader::{SHADERS, source};
pub use slots::Slots;
pub use timer::Timer;
pub use transfer::{download, read_mapped, storage, uniform};
pub use uniforms::Uniforms;
