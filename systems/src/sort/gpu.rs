use bytemuck::{Pod, Zeroable};
use sluice_engine::gpu::{Binding, Constant, GpuContext, Kernel, Slots};

/// `Radix` in `shaders/sort.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Radix {
    count: u32,
    tiles: u32,
    shift: u32,
    flags: u32,
    len: u32,
    blocks: u32,
    /// The key `by_id` leaves in radix order (the excluded particles').
    skip: u32,
    _pad: u32,
}

/// The structs above as `shaders/sort.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[sluice_engine::layout!(
    "Radix",
    Radix {
        count,
        tiles,
        shift,
        flags,
        len,
        blocks,
        skip
    }
)];

/// What `shaders/sort.wgsl` binds, binding i at index i; each pass binds its own. The
/// keys come in from the `key` column and the last pass writes the `order` column, in
/// place of `keys_in` and `index_out`.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    uniform("radix", "Radix"),
    // The keys in the order of the previous pass.
    buffer("keys_in", "u32", Read),
    // Per-tile digit counts (`count`), then their exclusive scan (`scan_down`),
    // digit-major.
    buffer("hist", "u32", ReadWrite),
    // Per-block sums of `hist` (`scan_reduce`), then their exclusive scan
    // (`scan_blocks`).
    buffer("sums", "u32", ReadWrite),
    // The permutation so far (read unless this is the first pass) and the one it
    // becomes.
    buffer("index_in", "u32", Read), buffer("keys_out", "u32", ReadWrite),
    buffer("index_out", "u32", ReadWrite),
    // Read by `by_id` alone.
    read(Id)
};

/// Keys a workgroup counts and scatters (`TILE` in the shader).
const TILE: u32 = 256;
/// Bits of a digit; `RADIX` = 2^DIGIT_BITS digits (`RADIX` in the shader).
const DIGIT_BITS: u32 = 8;
const RADIX: u32 = 1 << DIGIT_BITS;
/// Histogram entries a scan workgroup covers (`BLOCK` in the shader).
const BLOCK: u32 = 1024;
/// `FIRST` and `WRITE_KEYS` in the shader.
const FIRST: u32 = 1;
const WRITE_KEYS: u32 = 2;

/// The sizes and flags above, as `shaders/sort.wgsl` writes them.
pub const CONSTANTS: &[Constant] = &[
    Constant::U32("TILE", TILE),
    Constant::U32("RADIX", RADIX),
    Constant::U32("DIGIT_MASK", RADIX - 1),
    Constant::U32("BLOCK", BLOCK),
    Constant::U32("FIRST", FIRST),
    Constant::U32("WRITE_KEYS", WRITE_KEYS),
];

/// Digit passes for keys below `nkeys`: enough 8-bit digits for the largest key, and at
/// least one, which writes the identity when every key is 0.
fn passes(nkeys: u32) -> u32 {
    let bits = u32::BITS - nkeys.saturating_sub(1).leading_zeros();
    bits.div_ceil(DIGIT_BITS).max(1)
}

/// The scratch buffers of a sort of up to `capacity` keys.
struct Scratch {
    capacity: usize,
    /// Keys in the order of the previous pass (ping-pong).
    keys: [wgpu::Buffer; 2],
    /// The index ping-pong partner of the output order.
    index: wgpu::Buffer,
    /// Per-tile digit counts, then their exclusive scan.
    hist: wgpu::Buffer,
    /// Per-block sums of `hist`, then their exclusive scan.
    sums: wgpu::Buffer,
}

impl Scratch {
    fn new(gpu: &GpuContext, capacity: usize) -> Scratch {
        let tiles = (capacity as u32).div_ceil(TILE);
        let len = RADIX * tiles;
        let buffer = |label: &str, words: u32| {
            gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 4 * words.max(4) as u64,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            })
        };
        Scratch {
            capacity,
            keys: [
                buffer("sort keys a", capacity as u32),
                buffer("sort keys b", capacity as u32),
            ],
            index: buffer("sort index", capacity as u32),
            hist: buffer("sort histogram", len),
            sums: buffer("sort block sums", len.div_ceil(BLOCK)),
        }
    }
}

/// The GPU twin of `sort`: `shaders/sort.wgsl`, a stable LSD radix sort, five
/// dispatches for each 8-bit digit the keys need (one pass below 2^8 keys, two below
/// 2^16, three below 2^24), then `by_id`, which orders each key's run by id.
pub struct SortGpu {
    count: Kernel,
    scan_reduce: Kernel,
    scan_blocks: Kernel,
    scan_down: Kernel,
    scatter: Kernel,
    by_id: Kernel,
    scratch: Option<Scratch>,
    /// `Radix` of each digit pass (a step records them all before it is submitted), one
    /// buffer bound at a dynamic offset per pass.
    radices: Slots<Radix>,
}

impl SortGpu {
    pub fn new(gpu: &GpuContext) -> SortGpu {
        // Every pass binds its `Radix` at a dynamic offset into `radices`.
        let entry = |name| Kernel::with_dynamic(gpu, "sort.wgsl", name, BINDINGS, BINDINGS[0]);
        SortGpu {
            count: entry("count"),
            scan_reduce: entry("scan_reduce"),
            scan_blocks: entry("scan_blocks"),
            scan_down: entry("scan_down"),
            scatter: entry("scatter"),
            by_id: entry("by_id"),
            scratch: None,
            radices: Slots::new(gpu, "radix", passes(u32::MAX) as usize + 1),
        }
    }

    /// Writes into `order` (at least `n` u32s) the permutation that sorts the first `n`
    /// entries of `keys` (all below `nkeys`), and within a key by `ids`, with the columns
    /// already on the GPU. `keys` and `ids` are only read.
    pub fn dispatch<'a>(
        &'a mut self,
        gpu: &GpuContext,
        n: usize,
        nkeys: u32,
        keys: &'a wgpu::Buffer,
        ids: &'a wgpu::Buffer,
        order: &'a wgpu::Buffer,
    ) {
        if n == 0 {
            return;
        }
        let tiles = (n as u32).div_ceil(TILE);
        let len = RADIX * tiles;
        let blocks = len.div_ceil(BLOCK);
        let most = gpu.device.limits().max_compute_workgroups_per_dimension;
        assert!(
            tiles <= most,
            "sort: {n} keys need {tiles} workgroups, more than this adapter's {most}"
        );
        if self.scratch.as_ref().is_none_or(|s| s.capacity < n) {
            self.scratch = Some(Scratch::new(gpu, n));
        }
        let scratch = self.scratch.as_ref().expect("allocated above");
        let passes = passes(nkeys);
        for pass in 0..passes {
            // Every pass writes its keys: `by_id` reads the last pass's.
            let mut flags = WRITE_KEYS;
            if pass == 0 {
                flags |= FIRST;
            }
            let radix = Radix {
                count: n as u32,
                tiles,
                shift: DIGIT_BITS * pass,
                flags,
                len,
                blocks,
                skip: nkeys - 1,
                _pad: 0,
            };
            self.radices.set(gpu, pass as usize, &radix);
            let keys_in = if pass == 0 {
                keys
            } else {
                &scratch.keys[(pass as usize - 1) % 2]
            };
            let keys_out = &scratch.keys[pass as usize % 2];
            // `by_id` writes `order` from the last pass's `scratch.index`, so the passes
            // before alternate back from it.
            let (index_in, index_out) = if (passes - pass).is_multiple_of(2) {
                (&scratch.index, order)
            } else {
                (order, &scratch.index)
            };
            // Each entry point binds those of its pass's buffers it uses.
            let bind = |b: Binding| {
                let buffer = match b.name() {
                    "radix" => return self.radices.dynamic(),
                    "keys_in" => keys_in,
                    "hist" => &scratch.hist,
                    "sums" => &scratch.sums,
                    "index_in" => index_in,
                    "keys_out" => keys_out,
                    "id" => ids,
                    _ => index_out,
                };
                buffer.as_entire_buffer_binding()
            };
            let at = self.radices.offset(pass as usize);
            self.count.dispatch_at(gpu, tiles, at, bind);
            self.scan_reduce.dispatch_at(gpu, blocks, at, bind);
            self.scan_blocks.dispatch_at(gpu, 1, at, bind);
            self.scan_down.dispatch_at(gpu, blocks, at, bind);
            self.scatter.dispatch_at(gpu, tiles, at, bind);
        }
        let radix = Radix {
            count: n as u32,
            tiles,
            shift: 0,
            flags: 0,
            len,
            blocks,
            skip: nkeys - 1,
            _pad: 0,
        };
        self.radices.set(gpu, passes as usize, &radix);
        let sorted_keys = &scratch.keys[(passes as usize - 1) % 2];
        let bind = |b: Binding| {
            let buffer = match b.name() {
                "radix" => return self.radices.dynamic(),
                "keys_in" => sorted_keys,
                "index_in" => &scratch.index,
                "id" => ids,
                _ => order,
            };
            buffer.as_entire_buffer_binding()
        };
        let at = self.radices.offset(passes as usize);
        self.by_id.dispatch_at(gpu, tiles, at, bind);
    }
}
