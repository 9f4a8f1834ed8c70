use sluice_engine::Field;
use sluice_engine::gpu::{Binding, GpuContext, Kernel, WORKGROUP, resolve};

/// The GPU twin of `predict`: `shaders/predict.wgsl`, one thread per particle.
pub struct PredictGpu {
    kernel: Kernel,
}

/// What `shaders/predict.wgsl` binds, binding i at index i.
pub const BINDINGS: &[Binding] = &[
    Binding::Params,
    Binding::Grid,
    Binding::Column(Field::CellBegin),
    Binding::Column(Field::TimeStep),
    Binding::Column(Field::Acceleration),
    Binding::Column(Field::DensityRate),
    Binding::Column(Field::Position),
    Binding::Column(Field::Velocity),
    Binding::Column(Field::Density),
    Binding::Column(Field::Pressure),
    Binding::Column(Field::PositionPrev),
    Binding::Column(Field::VelocityPrev),
    Binding::Column(Field::DensityPrev),
];

impl PredictGpu {
    pub fn new(gpu: &GpuContext) -> PredictGpu {
        PredictGpu {
            kernel: Kernel::new(gpu, "predict.wgsl"),
        }
    }

    /// Dispatches over the `n` particles with `columns` in `BINDINGS` order.
    pub fn dispatch(&self, gpu: &GpuContext, n: usize, columns: [&wgpu::Buffer; 11]) {
        let bound = resolve(gpu, BINDINGS, &columns, |b| {
            unreachable!("predict owns no buffer ({})", b.name())
        });
        self.kernel
            .dispatch_ranges(gpu, &bound, (n as u32).div_ceil(WORKGROUP).max(1));
    }
}
