use glam::Vec3;
use sluice_engine::gpu::{Binding, GpuContext, Kernel, download, storage};
use sluice_engine::{Field, Grid, Kind};

/// What `shaders/bin.wgsl` binds, binding i at index i: its twin is this kernel, one
/// thread per particle.
pub const BINDINGS: &[Binding] = &[
    Binding::Grid,
    Binding::Read(Field::Position),
    Binding::Read(Field::Kind),
    Binding::Write(Field::CellKey),
];

/// The GPU twin of `bin`.
pub fn kernel(gpu: &GpuContext) -> Kernel {
    Kernel::new(gpu, "bin.wgsl", BINDINGS)
}

/// The sort keys of the particles, as `bin` computes them on the CPU: the GPU twin
/// alone, for parity tests.
pub fn gpu_keys(gpu: &GpuContext, grid: &Grid, pos: &[Vec3], kind: &[Kind]) -> Vec<u32> {
    let n = pos.len();
    let key = storage(gpu, "key", &vec![0u32; n]);
    gpu.set_grid(&grid.uniform(n as u32));
    let (pos, kind) = (storage(gpu, "pos", pos), storage(gpu, "kind", kind));
    kernel(gpu).dispatch(gpu, n as u32, |b| {
        match b.field() {
            Some(Field::Position) => &pos,
            Some(Field::Kind) => &kind,
            _ => &key,
        }
        .as_entire_buffer_binding()
    });
    download(gpu, &key, n)
}
