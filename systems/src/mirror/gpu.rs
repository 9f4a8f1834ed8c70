use sluice_engine::gpu::{Binding, GpuContext, Kernel, WORKGROUP, download, resolve, storage};
use sluice_engine::{Field, SimState};

/// What `shaders/mirror.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Column(Field::Position),
    Binding::Column(Field::GhostOffset),
    Binding::Column(Field::CellBegin),
    Binding::Column(Field::Density),
    Binding::Column(Field::Pressure),
];

/// The GPU twin of `mirror`: `shaders/mirror.wgsl`, one thread per boundary particle.
pub struct MirrorGpu {
    kernel: Kernel,
}

impl MirrorGpu {
    pub fn new(gpu: &GpuContext) -> MirrorGpu {
        MirrorGpu {
            kernel: Kernel::new(gpu, "mirror.wgsl"),
        }
    }

    /// Dispatches over the `n` particles' boundary ones, with the columns of `BINDINGS`
    /// in its order: pos, ghost, cell_begin, rho, press. The boundary's range comes from
    /// `cell_begin` on the GPU; the fluid's entries of rho and press are left alone.
    pub fn dispatch(&self, gpu: &GpuContext, n: usize, columns: [&wgpu::Buffer; 5]) {
        let bound = resolve(gpu, BINDINGS, &columns, |_| {
            unreachable!("mirror binds no buffer of its own")
        });
        // Every particle is an upper bound on the boundary ones.
        self.kernel
            .dispatch_ranges(gpu, &bound, (n as u32).div_ceil(WORKGROUP).max(1));
    }

    /// Uploads the state's columns, dispatches and downloads the whole density and
    /// pressure columns: the GPU twin alone.
    pub fn densities(&self, gpu: &GpuContext, s: &SimState) -> (Vec<f32>, Vec<f32>) {
        let p = &s.particles;
        let n = p.len();
        let pos = storage(gpu, "pos", &p.pos);
        let ghost = storage(gpu, "ghost", &p.ghost);
        let cell_begin = storage(gpu, "cell_begin", &s.cell_begin);
        let rho = storage(gpu, "rho", &p.rho);
        let press = storage(gpu, "press", &p.press);
        gpu.set_params(&s.params);
        gpu.set_grid(&s.grid.uniform(n as u32));
        self.dispatch(gpu, n, [&pos, &ghost, &cell_begin, &rho, &press]);
        (download(gpu, &rho, n), download(gpu, &press, n))
    }
}
