use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuContext, Kernel, Slots, WORKGROUP};

/// `Gather` in `shaders/reorder.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Gather {
    count: u32,
    width: u32,
    _pad: [u32; 2],
}

/// What `shaders/reorder.wgsl` binds, binding i at index i: the column permuted (`src`)
/// changes from dispatch to dispatch, through the scratch `dst`.
pub const BINDINGS: &[Binding] = &[
    Binding::Own("gather"),
    Binding::Column(Field::Order),
    Binding::Own("src"),
    Binding::Own("dst"),
];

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
            kernel: Kernel::new(gpu, "reorder.wgsl"),
            scratch: None,
            gathers: Slots::new(gpu, "gather", columns),
        }
    }

    /// `column[i] = column[order[i]]` for the first `n` elements of `width` words, the
    /// step's column number `index`.
    pub fn permute(
        &mut self,
        gpu: &GpuContext,
        index: usize,
        order: &wgpu::Buffer,
        column: &wgpu::Buffer,
        n: usize,
        width: u32,
    ) {
        let bytes = (n as u64 * width as u64 * 4).max(4);
        if self.scratch.as_ref().is_none_or(|b| b.size() < bytes) {
            self.scratch = Some(gpu.create_buffer(&wgpu::BufferDescriptor {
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
        self.gathers.set(gpu, index, &gather);
        let at = |b| Binding::at(BINDINGS, b);
        self.kernel.dispatch_ranges(
            gpu,
            &[
                (at(Binding::Own("gather")), self.gathers.binding(index)),
                (
                    at(Binding::Column(Field::Order)),
                    order.as_entire_buffer_binding(),
                ),
                (at(Binding::Own("src")), column.as_entire_buffer_binding()),
                (at(Binding::Own("dst")), scratch.as_entire_buffer_binding()),
            ],
            (n as u32).div_ceil(WORKGROUP).max(1),
        );
        gpu.encode(|e| e.copy_buffer_to_buffer(scratch, 0, column, 0, bytes));
    }
}
