use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use sluice_engine::gpu::{
    Binding, GpuContext, Kernel, WORKGROUP, download, resolve, storage, uniform,
};
use sluice_engine::scene::{HeightProbe, PressureProbe};
use sluice_engine::{Field, Params, SimState};

/// What `shaders/probe.wgsl` binds, binding i at index i; `pick` binds the first four.
pub const BINDINGS: &[Binding] = &[
    Binding::Own("setup"),
    Binding::Own("gauges"),
    Binding::Own("masses"),
    Binding::Own("out"),
    Binding::Params,
    Binding::Grid,
    Binding::Column(Field::Position),
    Binding::Column(Field::Density),
    Binding::Column(Field::Pressure),
    Binding::Column(Field::CellBegin),
];

/// Bindings of the `pick` pass: the first ones of `BINDINGS`.
const PICK: usize = 4;

/// `Setup` in `shaders/probe.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ProbeSetup {
    top: f32,
    step: f32,
    limit: f32,
    heights: u32,
    pressures: u32,
    stride: u32,
    up: u32,
    _pad: u32,
}

/// `Gauge` in `shaders/probe.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct GaugeGeometry {
    at: [f32; 4],
    fluid_at: [f32; 4],
    points: u32,
    _pad: [u32; 3],
}

fn vec4(v: Vec3) -> [f32; 4] {
    [v.x, v.y, v.z, 0.0]
}

/// The points `height` scans from `top` down to `bottom`, counted with its own running
/// subtraction so that the GPU, which repeats it, visits the same ones.
fn scan_points(top: f32, step: f32, bottom: f32) -> u32 {
    let (mut z, mut points) = (top, 1);
    while z > bottom {
        z = (z - step).max(bottom);
        points += 1;
    }
    points
}

/// The GPU twin of `probe`: `shaders/probe.wgsl`, a thread per (height gauge, scan
/// point) and per pressure gauge, then a thread per height gauge picking its crossing.
/// The gauge geometry and the scratch buffers are made once; a sample reads back only
/// its row, one float per column.
pub struct ProbeGpu {
    scan: Kernel,
    pick: Kernel,
    setup: wgpu::Buffer,
    gauges: wgpu::Buffer,
    /// The fluid mass at every scan point, `stride` per height gauge.
    masses: wgpu::Buffer,
    /// The row: each height, then each pressure gauge's two pressures.
    out: wgpu::Buffer,
    heights: u32,
    threads: u32,
    columns: usize,
}

impl ProbeGpu {
    /// The twin for these gauges under `params` (the scan runs from the top of the
    /// domain in steps of dp / 4, as on the CPU).
    pub fn new(
        gpu: &GpuContext,
        heights: &[HeightProbe],
        pressures: &[PressureProbe],
        params: &Params,
    ) -> ProbeGpu {
        let up = params.dim as usize - 1;
        let top = params.domain_max[up];
        let step = 0.25 * params.dp;
        let mut gauges: Vec<GaugeGeometry> = heights
            .iter()
            .map(|g| GaugeGeometry {
                at: vec4(g.at),
                fluid_at: [0.0; 4],
                points: scan_points(top, step, g.at[up]),
                _pad: [0; 3],
            })
            .collect();
        let stride = gauges.iter().map(|g| g.points).max().unwrap_or(1);
        gauges.extend(pressures.iter().map(|g| GaugeGeometry {
            at: vec4(g.at),
            fluid_at: vec4(g.fluid_at),
            points: 0,
            _pad: [0; 3],
        }));
        // A runtime-sized array binds at least one element.
        if gauges.is_empty() {
            gauges.push(GaugeGeometry::zeroed());
        }
        let setup = ProbeSetup {
            top,
            step,
            limit: if params.dim == 3 { 0.5 } else { 0.4 } * params.mass,
            heights: heights.len() as u32,
            pressures: pressures.len() as u32,
            stride,
            up: up as u32,
            _pad: 0,
        };
        let scans = setup.heights * stride;
        let columns = heights.len() + 2 * pressures.len();
        ProbeGpu {
            scan: Kernel::entry(gpu, "probe.wgsl", "scan"),
            pick: Kernel::entry(gpu, "probe.wgsl", "pick"),
            setup: uniform(gpu, "probe setup", &setup),
            gauges: storage(gpu, "gauges", &gauges),
            masses: storage(gpu, "scan masses", &vec![0f32; scans.max(1) as usize]),
            out: storage(gpu, "gauge row", &vec![0f32; columns.max(1)]),
            heights: setup.heights,
            threads: scans + setup.pressures,
            columns,
        }
    }

    /// One sample of `s` with its columns already on the GPU (pos, rho, press,
    /// cell_begin): the row `run_cpu` appends. The particle ranges come from
    /// `cell_begin` on the GPU; the row is the only readback.
    pub fn sample(&self, gpu: &GpuContext, columns: [&wgpu::Buffer; 4]) -> Vec<f32> {
        let bound = resolve(gpu, BINDINGS, &columns, |b| {
            match b {
                Binding::Own("setup") => &self.setup,
                Binding::Own("gauges") => &self.gauges,
                Binding::Own("masses") => &self.masses,
                _ => &self.out,
            }
            .as_entire_buffer_binding()
        });
        self.scan
            .dispatch_ranges(gpu, &bound, self.threads.div_ceil(WORKGROUP).max(1));
        if self.heights > 0 {
            self.pick
                .dispatch_ranges(gpu, &bound[..PICK], self.heights.div_ceil(WORKGROUP));
        }
        download(gpu, &self.out, self.columns)
    }

    /// Uploads the state's columns and samples it: the GPU twin alone, for parity tests.
    pub fn row(&self, gpu: &GpuContext, s: &SimState) -> Vec<f32> {
        let p = &s.particles;
        let pos = storage(gpu, "pos", &p.pos);
        let rho = storage(gpu, "rho", &p.rho);
        let press = storage(gpu, "press", &p.press);
        let cell_begin = storage(gpu, "cell_begin", &s.cell_begin);
        gpu.set_params(&s.params);
        gpu.set_grid(&s.grid.uniform(p.len() as u32));
        self.sample(gpu, [&pos, &rho, &press, &cell_begin])
    }
}
