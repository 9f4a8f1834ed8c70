use bytemuck::{Pod, Zeroable};
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots};

/// `Table` in `shaders/tabulate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Table {
    count: u32,
    entries: u32,
    _pad: [u32; 2],
}

/// The structs above as `shaders/tabulate.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] =
    &[sluice_engine::layout!("Table", Table { count, entries })];

/// What `shaders/tabulate.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    uniform("table", "Table"), read(CellKey), write(CellBegin)
};

/// The GPU twin of `tabulate`: `shaders/tabulate.wgsl`, one thread per entry of
/// `cell_begin`.
pub struct TabulateGpu {
    kernel: Kernel,
    /// `Table` (rewritten only when the particle count changes).
    table: Slots<Table>,
}

impl TabulateGpu {
    pub fn new(gpu: &GpuContext) -> TabulateGpu {
        TabulateGpu {
            kernel: Kernel::new(gpu, "tabulate.wgsl", BINDINGS),
            table: Slots::new(gpu, "table", 1),
        }
    }

    /// `Table` for `n` keys into `entries` (nkeys + 1) entries, bound.
    fn table(&self, gpu: &GpuContext, n: usize, entries: usize) -> wgpu::BufferBinding<'_> {
        let table = Table {
            count: n as u32,
            entries: entries as u32,
            _pad: [0; 2],
        };
        self.table.set(gpu, 0, &table);
        self.table.binding(0)
    }

    /// Fills the `entries` (nkeys + 1) of `cell_begin` from the first `n` sorted keys,
    /// with the columns of `g`.
    pub fn dispatch(&self, g: &GpuColumns, n: usize, entries: usize) {
        let table = self.table(&g.ctx, n, entries);
        let own = |b| matches!(b, Binding::Uniform(..)).then(|| table.clone());
        self.kernel.dispatch_over(g, entries as u32, own);
    }
}
