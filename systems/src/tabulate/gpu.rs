use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{
    Binding, GpuContext, Kernel, Slots, WORKGROUP, download, resolve, storage,
};

/// `Table` in `shaders/tabulate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Table {
    count: u32,
    entries: u32,
    _pad: [u32; 2],
}

/// What `shaders/tabulate.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Own("table"),
    Binding::Column(Field::CellKey),
    Binding::Column(Field::CellBegin),
];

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
            kernel: Kernel::new(gpu, "tabulate.wgsl"),
            table: Slots::new(gpu, "table", 1),
        }
    }

    /// Fills the `entries` (nkeys + 1) of `cell_begin` from the first `n` sorted keys,
    /// with the columns already on the GPU.
    pub fn dispatch(
        &self,
        gpu: &GpuContext,
        n: usize,
        entries: usize,
        keys: &wgpu::Buffer,
        cell_begin: &wgpu::Buffer,
    ) {
        let table = Table {
            count: n as u32,
            entries: entries as u32,
            _pad: [0; 2],
        };
        self.table.set(gpu, 0, &table);
        let bound = resolve(gpu, BINDINGS, &[keys, cell_begin], |_| {
            self.table.binding(0)
        });
        self.kernel
            .dispatch_ranges(gpu, &bound, (entries as u32).div_ceil(WORKGROUP).max(1));
    }

    /// `cell_begin` for keys below `nkeys`, as `tabulate` computes it on the CPU, from
    /// sorted keys uploaded here: the GPU twin alone, for parity tests.
    pub fn cell_begin(&self, gpu: &GpuContext, sorted_keys: &[u32], nkeys: u32) -> Vec<u32> {
        let entries = nkeys as usize + 1;
        let keys = storage(gpu, "key", sorted_keys);
        let cell_begin = storage(gpu, "cell_begin", &vec![0u32; entries]);
        self.dispatch(gpu, sorted_keys.len(), entries, &keys, &cell_begin);
        download(gpu, &cell_begin, entries)
    }
}
