use bytemuck::{Pod, Zeroable};
use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, Slots, download};

/// `Refreshing` in `shaders/refresh.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
struct Refreshing {
    count: u32,
    width: u32,
    at: u32,
    first: u32,
}

/// The structs above as `shaders/refresh.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[sluice_engine::layout!(
    "Refreshing",
    Refreshing {
        count,
        width,
        at,
        first
    }
)];

/// What `shaders/refresh.wgsl` binds, binding i at index i: `src` and `dst` are a
/// column and a packed buffer, one way or the other.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    uniform("refreshing", "Refreshing"), read(Order),
    buffer("inverse", "u32", ReadWrite), buffer("lists", "u32", Read),
    buffer("src", "u32", Read), buffer("dst", "u32", ReadWrite)
};

/// Dispatches a refresh records at most: the inversion, two parcels of seven columns
/// (six and the ids), the halo's ids, and six columns unpacked from each side.
const PASSES: usize = 40;

/// The GPU twin of `refresh`: the halo lists' particles packed on the GPU, and only
/// they cross to the host and back.
pub struct RefreshGpu {
    invert: Kernel,
    pack: Kernel,
    unpack: Kernel,
    slots: Slots<Refreshing>,
    next: usize,
    inverse: wgpu::Buffer,
    lists: wgpu::Buffer,
    packed: wgpu::Buffer,
    received: wgpu::Buffer,
}

fn buffer(gpu: &GpuContext, label: &str, bytes: u64) -> wgpu::Buffer {
    gpu.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: (bytes + bytes / 4).max(16).next_multiple_of(4),
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Makes `b` hold at least `bytes`.
fn fit(gpu: &GpuContext, b: &mut wgpu::Buffer, label: &str, bytes: u64) {
    if b.size() < bytes {
        *b = buffer(gpu, label, bytes);
    }
}

impl RefreshGpu {
    pub fn new(gpu: &GpuContext) -> RefreshGpu {
        let entry = |name| Kernel::entry(gpu, "refresh.wgsl", name, BINDINGS);
        RefreshGpu {
            invert: entry("invert"),
            pack: entry("pack"),
            unpack: entry("unpack"),
            slots: Slots::new(gpu, "refreshing", PASSES),
            next: 0,
            inverse: buffer(gpu, "refresh inverse", 0),
            lists: buffer(gpu, "refresh lists", 0),
            packed: buffer(gpu, "refresh packed", 0),
            received: buffer(gpu, "refresh received", 0),
        }
    }

    /// A slot holding the pass over the list `(first, count)` of column `f`, packed
    /// from word `at`.
    fn slot(&mut self, g: &GpuColumns, (first, m): (usize, usize), f: Field, at: u32) -> usize {
        let value = Refreshing {
            count: m as u32,
            width: f.words(),
            at,
            first: first as u32,
        };
        let slot = self.next;
        self.next += 1;
        self.slots.set(&g.ctx, slot, &value);
        slot
    }

    /// Uploads the lists (indices before the sort) and maps them to the particles'
    /// places now, for the `n` particles of the step.
    pub fn begin(&mut self, g: &GpuColumns, lists: &[u32], n: usize) {
        self.next = 0;
        let gpu = &g.ctx;
        fit(
            gpu,
            &mut self.lists,
            "refresh lists",
            4 * lists.len() as u64,
        );
        fit(gpu, &mut self.inverse, "refresh inverse", 4 * n as u64);
        gpu.write(&self.lists, 0, bytemuck::cast_slice(lists));
        // `invert` reads the count alone: the particles, one word each.
        let slot = self.slot(g, (0, n), Field::Order, 0);
        self.invert.dispatch(
            gpu,
            n as u32,
            g.bind(|b| match b {
                Binding::Uniform(..) => Some(self.slots.binding(slot)),
                Binding::Buffer("inverse", ..) => Some(self.inverse.as_entire_buffer_binding()),
                _ => None,
            }),
        );
    }

    /// Downloads `fields` of the particles of each list `(first, count)`, field by
    /// field and list by list, as 32-bit words.
    pub fn pack(&mut self, g: &GpuColumns, lists: &[((usize, usize), &[Field])]) -> Vec<u32> {
        let words: u64 = lists
            .iter()
            .map(|((_, m), fields)| {
                *m as u64 * fields.iter().map(|f| f.words() as u64).sum::<u64>()
            })
            .sum();
        fit(&g.ctx, &mut self.packed, "refresh packed", 4 * words);
        let mut at = 0u32;
        for &((first, m), fields) in lists {
            for &f in fields {
                if m > 0 {
                    let slot = self.slot(g, (first, m), f, at);
                    self.dispatch(g, &self.pack, slot, m, (g.buffer(f), &self.packed));
                }
                at += m as u32 * f.words();
            }
        }
        download(&g.ctx, &self.packed, words as usize)
    }

    /// Writes `values` (field by field, as `pack` lays them) over the particles of the
    /// list `(first, count)`, column by column of `fields`.
    pub fn unpack(
        &mut self,
        g: &GpuColumns,
        (first, m): (usize, usize),
        fields: &[Field],
        values: &[u32],
    ) {
        if m == 0 {
            return;
        }
        fit(
            &g.ctx,
            &mut self.received,
            "refresh received",
            4 * values.len() as u64,
        );
        // A write lands after what was recorded before it (`GpuContext::write`), so the
        // other side's unpacking has read this buffer by then.
        g.ctx.write(&self.received, 0, bytemuck::cast_slice(values));
        let mut at = 0u32;
        for &f in fields {
            let slot = self.slot(g, (first, m), f, at);
            self.dispatch(g, &self.unpack, slot, m, (&self.received, g.buffer(f)));
            at += m as u32 * f.words();
        }
    }

    fn dispatch(
        &self,
        g: &GpuColumns,
        kernel: &Kernel,
        slot: usize,
        m: usize,
        (src, dst): (&wgpu::Buffer, &wgpu::Buffer),
    ) {
        kernel.dispatch(
            &g.ctx,
            m as u32,
            g.bind(|b| match b {
                Binding::Uniform(..) => Some(self.slots.binding(slot)),
                Binding::Buffer("inverse", ..) => Some(self.inverse.as_entire_buffer_binding()),
                Binding::Buffer("lists", ..) => Some(self.lists.as_entire_buffer_binding()),
                Binding::Buffer("src", ..) => Some(src.as_entire_buffer_binding()),
                Binding::Buffer("dst", ..) => Some(dst.as_entire_buffer_binding()),
                _ => None,
            }),
        );
    }
}
