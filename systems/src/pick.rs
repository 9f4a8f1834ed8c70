//! What the GPU twins of `exchange` and `migrate` share (`shaders/common/pick.wgsl`):
//! sorting a rank's particles into lists on the GPU, packing the columns of a list for
//! the host to send, compacting the columns to a list, and appending what a neighbour
//! sent. Of a GPU rank's columns only what crosses a cut then goes through the host:
//! the halo, the leavers, and a few counts.

use bytemuck::{Pod, Zeroable};
use sluice_engine::gpu::{Binding, Constant, GpuColumns, GpuContext, Kernel, Slots, download};
use sluice_engine::{Field, PARTICLE_STATE, Particles};

/// The bindings of a shader that includes `common/pick.wgsl`, binding i at index i: the
/// twin's own (`$own`), then the picking passes' buffers, the same in every such shader
/// (`src` is whichever column is packed).
macro_rules! picking_bindings {
    ($($own:tt)*) => {
        sluice_engine::bindings! {
            $($own)*,
            uniform("pick", "Pick"), uniform("packing", "Pack"),
            buffer("tiles", "u32", ReadWrite), buffer("lists", "u32", ReadWrite),
            buffer("totals", "u32", ReadWrite), buffer("src", "u32", Read),
            buffer("dst", "u32", ReadWrite)
        }
    };
}
pub(crate) use picking_bindings;

/// Lists a pass sorts into (`LISTS` in the shader).
const LISTS: usize = 3;
/// Particles a tile counts (`TILE` in the shader, one workgroup).
const TILE: u32 = 64;
/// The sizes above, as `shaders/common/pick.wgsl` writes them.
pub const CONSTANTS: &[Constant] = &[
    Constant::U32("LISTS", LISTS as u32),
    Constant::U32("TILE", TILE),
];
/// Pack dispatches a step records at most: two parcels of every persistent column and
/// the compaction of every column, with room to spare.
const PACKS: usize = 64;

/// `Pick` in `shaders/common/pick.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
struct Pick {
    count: u32,
    tiles: u32,
    capacity: u32,
    _pad: u32,
}

/// `Pack` in `shaders/common/pick.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
struct Pack {
    list: u32,
    count: u32,
    width: u32,
    at: u32,
}

/// The structs above as `shaders/common/pick.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[
    sluice_engine::layout!(
        "Pick",
        Pick {
            count,
            tiles,
            capacity
        }
    ),
    sluice_engine::layout!(
        "Pack",
        Pack {
            list,
            count,
            width,
            at
        }
    ),
];

/// The particle columns a parcel carries, of a run whose columns are `columns`.
pub fn persistent(columns: &[Field]) -> Vec<Field> {
    PARTICLE_STATE
        .iter()
        .copied()
        .filter(|f| columns.contains(f))
        .collect()
}

/// The passes of `common/pick.wgsl` as a twin's shader includes them, with their
/// scratch buffers.
pub struct Picker {
    tally: Kernel,
    offsets: Kernel,
    place: Kernel,
    pack: Kernel,
    pick: Slots<Pick>,
    packs: Slots<Pack>,
    /// The next free slot of `packs` this step.
    next: usize,
    tiles: wgpu::Buffer,
    lists: wgpu::Buffer,
    totals: wgpu::Buffer,
    packed: wgpu::Buffer,
    scratch: wgpu::Buffer,
    /// Particles the lists have room for.
    capacity: usize,
}

fn storage(gpu: &GpuContext, label: &str, bytes: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    gpu.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16).next_multiple_of(4),
        usage: wgpu::BufferUsages::STORAGE | usage,
        mapped_at_creation: false,
    })
}

impl Picker {
    /// The passes of `shader`, whose bindings are `bindings` (the twin's
    /// classification uniform among them).
    pub fn new(gpu: &GpuContext, shader: &str, bindings: &'static [Binding]) -> Picker {
        let entry = |name| Kernel::entry(gpu, shader, name, bindings);
        let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        Picker {
            tally: entry("tally"),
            offsets: entry("offsets"),
            place: entry("place"),
            pack: entry("pack"),
            pick: Slots::new(gpu, "pick", 1),
            packs: Slots::new(gpu, "pack", PACKS),
            next: 0,
            tiles: storage(gpu, "pick tiles", 0, copy),
            lists: storage(gpu, "pick lists", 0, copy),
            totals: storage(gpu, "pick totals", 0, copy),
            packed: storage(gpu, "pick packed", 0, copy),
            scratch: storage(gpu, "pick scratch", 0, copy),
            capacity: 0,
        }
    }

    /// Sorts particles `0..n` of `g` into the lists by the shader's `classify` (which
    /// reads the twin's uniform, `class`), and returns each list's length: the only
    /// download, three counts.
    pub fn sort(&mut self, g: &GpuColumns, n: usize, class: wgpu::BufferBinding<'_>) -> [usize; 3] {
        let gpu = &g.ctx;
        let tiles = (n as u32).div_ceil(TILE).max(1);
        if n > self.capacity {
            self.capacity = n + n / 4;
            let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
            let lists = (LISTS * self.capacity * 4) as u64;
            let tiles = LISTS as u64 * 4 * (self.capacity as u64).div_ceil(TILE as u64);
            self.lists = storage(gpu, "pick lists", lists, copy);
            self.tiles = storage(gpu, "pick tiles", tiles, copy);
        }
        self.next = 0;
        let pick = Pick {
            count: n as u32,
            tiles,
            capacity: self.capacity as u32,
            _pad: 0,
        };
        self.pick.set(gpu, 0, &pick);
        let bind = |b: Binding| match b {
            Binding::Uniform("pick", _) => Some(self.pick.binding(0)),
            Binding::Uniform("packing", _) => None,
            Binding::Uniform(..) => Some(class.clone()),
            Binding::Buffer("tiles", ..) => Some(self.tiles.as_entire_buffer_binding()),
            Binding::Buffer("lists", ..) => Some(self.lists.as_entire_buffer_binding()),
            Binding::Buffer("totals", ..) => Some(self.totals.as_entire_buffer_binding()),
            _ => None,
        };
        self.tally.dispatch_groups(gpu, tiles, g.bind(bind));
        self.offsets.dispatch_groups(gpu, 1, g.bind(bind));
        self.place.dispatch_groups(gpu, tiles, g.bind(bind));
        let totals: Vec<u32> = download(gpu, &self.totals, LISTS);
        [0, 1, 2].map(|l| totals[l] as usize)
    }

    /// Records a copy of `count` elements of the column of `field` at the indices list
    /// `list` holds into `dst`, from word `at` on.
    fn record_pack(
        &mut self,
        g: &GpuColumns,
        (list, count): (usize, usize),
        field: Field,
        dst: &wgpu::Buffer,
        at: u64,
    ) {
        if count == 0 {
            return;
        }
        let slot = self.next;
        self.next += 1;
        let pack = Pack {
            list: list as u32,
            count: count as u32,
            width: field.words(),
            at: at as u32,
        };
        self.packs.set(&g.ctx, slot, &pack);
        let src = g.buffer(field);
        self.pack.dispatch(
            &g.ctx,
            count as u32,
            g.bind(|b| match b {
                Binding::Uniform("pick", _) => Some(self.pick.binding(0)),
                Binding::Uniform("packing", _) => Some(self.packs.binding(slot)),
                Binding::Buffer("lists", ..) => Some(self.lists.as_entire_buffer_binding()),
                Binding::Buffer("src", ..) => Some(src.as_entire_buffer_binding()),
                Binding::Buffer("dst", ..) => Some(dst.as_entire_buffer_binding()),
                _ => None,
            }),
        );
    }

    /// The particles of each of `lists` ((list, length), from `sort`) with their
    /// columns `fields`, as parcels, and the indices each list holds: one download of
    /// what they are, no more.
    pub fn parcels(
        &mut self,
        g: &GpuColumns,
        lists: &[(usize, usize)],
        fields: &[Field],
    ) -> Vec<(Particles, Vec<usize>)> {
        let per_particle: u64 = fields.iter().map(|f| f.words() as u64).sum::<u64>() + 1;
        let words: u64 = lists.iter().map(|&(_, m)| m as u64 * per_particle).sum();
        if words * 4 > self.packed.size() {
            let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
            self.packed = storage(&g.ctx, "pick packed", words * 4 + words, copy);
        }
        let packed = self.packed.clone();
        let mut at = 0;
        for &(list, m) in lists {
            for &f in fields {
                self.record_pack(g, (list, m), f, &packed, at);
                at += m as u64 * f.words() as u64;
            }
            let from = (list * self.capacity * 4) as u64;
            if m > 0 {
                let lists = &self.lists;
                g.ctx.encode(|e| {
                    e.copy_buffer_to_buffer(lists, from, &packed, at * 4, m as u64 * 4)
                });
            }
            at += m as u64;
        }
        let bytes: Vec<u32> = download(&g.ctx, &packed, words as usize);
        let bytes: &[u8] = bytemuck::cast_slice(&bytes);
        let mut at = 0;
        let mut take = |n: usize| {
            let piece = &bytes[at..at + 4 * n];
            at += 4 * n;
            piece
        };
        lists
            .iter()
            .map(|&(_, m)| {
                let mut p = Particles::default();
                for &f in fields {
                    p.set_bytes(f, take(m * f.words() as usize));
                }
                let indices: &[u32] = bytemuck::cast_slice(take(m));
                (p, indices.iter().map(|&i| i as usize).collect())
            })
            .collect()
    }

    /// Makes each of the columns `fields` hold, in order, the `count` particles list
    /// `list` holds, on the GPU (the rest of each buffer is left as it was).
    pub fn compact(&mut self, g: &GpuColumns, (list, count): (usize, usize), fields: &[Field]) {
        let widest = fields.iter().map(|f| f.words()).max().unwrap_or(1) as u64;
        if count as u64 * widest * 4 > self.scratch.size() {
            let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
            let bytes = count as u64 * widest * 5;
            self.scratch = storage(&g.ctx, "pick scratch", bytes, copy);
        }
        let scratch = self.scratch.clone();
        for &f in fields {
            self.record_pack(g, (list, count), f, &scratch, 0);
            let column = g.buffer(f);
            let bytes = count as u64 * f.words() as u64 * 4;
            if bytes > 0 {
                g.ctx
                    .encode(|e| e.copy_buffer_to_buffer(&scratch, 0, column, 0, bytes));
            }
        }
    }
}

/// Appends `parcel` to the GPU columns `fields` of `g` from particle `at` on: its
/// persistent columns as sent, the per-step ones zero, as `Particles::append` does on
/// the host.
pub fn append(g: &mut GpuColumns, at: usize, parcel: &Particles, fields: &[Field]) {
    let m = parcel.len();
    for &f in fields {
        g.resize(f, at, at + m);
        if PARTICLE_STATE.contains(&f) {
            g.write_from(f, at, parcel.bytes(f));
        } else {
            g.zero(f, at, m);
        }
    }
}
