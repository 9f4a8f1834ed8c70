use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots};

/// `Gather` in `shaders/reorder.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Gather {
    count: u32,
    width: u32,
    _pad: [u32; 2],
}

/// The structs above as `shaders/reorder.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] =
    &[sluice_engine::layout!("Gather", Gather { count, width })];

/// What `shaders/reorder.wgsl` binds, binding i at index i: the column permuted (`src`)
/// changes from dispatch to dispatch, through the scratch `dst`.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    uniform("gather", "Gather"), read(Order), buffer("src", "u32", Read),
    buffer("dst", "u32", ReadWrite)
};

/// The GPU twin of `reorder`: `shaders/reorder.wgsl`, one thread per particle and a
/// dispatch per column, through a scratch buffer copied back (the columns keep their
/// buffers, so nothing else has to rebind).
pub struct ReorderGpu {
    kernel: Kernel,
    scratch: Option<wgpu::Buffer>,
    /// `Gather` of each column permuted in a step (a step records them all before it
    /// is submitted, so each needs its own).
    gathers: Slots<Gather>,
}

impl ReorderGpu {
    /// The twin for `columns` columns a step.
    pub fn new(gpu: &GpuContext, columns: usize) -> ReorderGpu {
        ReorderGpu {
            kernel: Kernel::new(gpu, "reorder.wgsl", BINDINGS),
            scratch: None,
            gathers: Slots::new(gpu, "gather", columns),
        }
    }

    /// `column[i] = column[order[i]]` for the first `n` particles of the column of
    /// `field` in `g`, the step's column number `index`.
    pub fn permute(&mut self, g: &GpuColumns, index: usize, field: Field, n: usize) {
        let width = field.words();
        let bytes = (n as u64 * width as u64 * 4).max(4);
        if self.scratch.as_ref().is_none_or(|b| b.size() < bytes) {
            self.scratch = Some(g.ctx.create_buffer(&wgpu::BufferDescriptor {
                label: Some("reorder scratch"),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }));
        }
        let scratch = self.scratch.as_ref().expect("allocated above");
        let gather = Gather {
            count: n as u32,
            width,
            _pad: [0; 2],
        };
        self.gathers.set(&g.ctx, index, &gather);
        let column = g.buffer(field);
        self.kernel.dispatch_over(g, n as u32, |b| match b {
            Binding::Uniform(..) => Some(self.gathers.binding(index)),
            Binding::Buffer("src", ..) => Some(column.as_entire_buffer_binding()),
            Binding::Buffer(..) => Some(scratch.as_entire_buffer_binding()),
            _ => None,
        });
        g.ctx
            .encode(|e| e.copy_buffer_to_buffer(scratch, 0, column, 0, bytes));
    }
}
