use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use sluice_engine::Params;
use sluice_engine::gpu::{Binding, GpuColumns, GpuContext, Kernel, read_mapped, storage, uniform};
use sluice_engine::scene::{ForceProbe, HeightProbe, PressureProbe};
use sluice_profiling::GAUGE_BATCH_TARGET;

/// What `shaders/probe.wgsl` binds, binding i at index i; each pass binds those it
/// uses. `out` is the gauge log's row.
pub const BINDINGS: &[Binding] = sluice_engine::bindings! {
    uniform("setup", "Setup"), buffer("gauges", "Gauge", Read),
    buffer("masses", "f32", ReadWrite), buffer("out", "f32", ReadWrite), Params, Grid,
    read(Position), read(Density), read(Pressure), read(CellBegin),
    buffer("bodies", "vec2<u32>", Read), read(Velocity), read(Id)
};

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
    forces: u32,
    dim: u32,
    _pad: [u32; 3],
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

/// The structs above as `shaders/probe.wgsl` must lay them out.
pub const LAYOUTS: &[sluice_engine::gpu::Layout] = &[
    sluice_engine::layout!(
        "Setup",
        ProbeSetup {
            top,
            step,
            limit,
            heights,
            pressures,
            stride,
            up,
            forces,
            dim
        }
    ),
    sluice_engine::layout!(
        "Gauge",
        GaugeGeometry {
            at,
            fluid_at,
            points
        }
    ),
];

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

/// Rows a batch holds: a full batch is read back after the step that filled it, in
/// the readback wait that step makes anyway.
pub const BATCH: usize = 256;

/// The GPU twin of `probe`: `shaders/probe.wgsl`, a thread per (height gauge, scan
/// point) and per pressure gauge, then a thread per height gauge picking its crossing,
/// and a workgroup per force gauge.
/// Each sample's row is copied, in the step's recording, into the next row of a
/// mappable batch buffer, so a sample adds no submit and no wait of its own; the host
/// reads the batch back when it is full and whenever the executor syncs (`take`). The
/// gauge geometry, the scratch buffers and the batch are made once.
pub struct ProbeGpu {
    scan: Kernel,
    pick: Kernel,
    force: Kernel,
    setup: wgpu::Buffer,
    gauges: wgpu::Buffer,
    /// The fluid mass at every scan point, `stride` per height gauge.
    masses: wgpu::Buffer,
    /// The row: each height, then each pressure gauge's two pressures.
    out: wgpu::Buffer,
    /// Each force gauge's body, the ids (start, end) of its particles.
    bodies: wgpu::Buffer,
    /// `BATCH` rows, copied from `out` one per sample.
    batch: wgpu::Buffer,
    /// The times of the rows in `batch` not yet read back.
    pending: Vec<f64>,
    heights: u32,
    forces: u32,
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
        forces: &[ForceProbe],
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
            forces: forces.len() as u32,
            dim: params.dim,
            _pad: [0; 3],
        };
        let scans = setup.heights * stride;
        let columns = heights.len() + 2 * pressures.len() + params.dim as usize * forces.len();
        let mut bodies: Vec<[u32; 2]> = forces.iter().map(|f| [f.ids.start, f.ids.end]).collect();
        if bodies.is_empty() {
            bodies.push([0; 2]);
        }
        let batch = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gauge batch"),
            size: (BATCH * 4 * columns.max(1)) as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ProbeGpu {
            scan: Kernel::entry(gpu, "probe.wgsl", "scan", BINDINGS),
            pick: Kernel::entry(gpu, "probe.wgsl", "pick", BINDINGS),
            force: Kernel::entry(gpu, "probe.wgsl", "force", BINDINGS),
            setup: uniform(gpu, "probe setup", &setup),
            gauges: storage(gpu, "gauges", &gauges),
            masses: storage(gpu, "scan masses", &vec![0f32; scans.max(1) as usize]),
            out: storage(gpu, "gauge row", &vec![0f32; columns.max(1)]),
            bodies: storage(gpu, "force bodies", &bodies),
            batch,
            pending: Vec::with_capacity(BATCH),
            heights: setup.heights,
            forces: setup.forces,
            threads: scans + setup.pressures,
            columns,
        }
    }

    /// Whether the batch has no room for another row.
    pub fn is_full(&self) -> bool {
        self.pending.len() == BATCH
    }

    /// Records one sample, at simulated time `time`, of the columns of `g` into the
    /// next row of the batch; the particle ranges come from `cell_begin` on the GPU. The
    /// batch must have room (`is_full`).
    pub fn sample(&mut self, g: &GpuColumns, time: f64) {
        assert!(
            !self.is_full(),
            "a full gauge batch is taken before the next sample"
        );
        let gpu = &g.ctx;
        let bind = g.bind(|b| {
            let buffer = match b {
                Binding::Uniform(..) => &self.setup,
                Binding::Buffer("gauges", ..) => &self.gauges,
                Binding::Buffer("masses", ..) => &self.masses,
                Binding::Buffer("bodies", ..) => &self.bodies,
                Binding::Buffer(..) => &self.out,
                _ => return None,
            };
            Some(buffer.as_entire_buffer_binding())
        });
        self.scan.dispatch(gpu, self.threads, &bind);
        if self.heights > 0 {
            self.pick.dispatch(gpu, self.heights, &bind);
        }
        if self.forces > 0 {
            self.force.dispatch_groups(gpu, self.forces, &bind);
        }
        let row = 4 * self.columns as u64;
        if row > 0 {
            let at = self.pending.len() as u64 * row;
            gpu.encode(|e| e.copy_buffer_to_buffer(&self.out, 0, &self.batch, at, row));
        }
        self.pending.push(time);
    }

    /// The samples recorded since the last `take`, as (time, row), in order; the batch
    /// is empty after. Their copies are submitted first if they are not yet (a step's
    /// are, with the step), so after a step this maps the batch and submits nothing.
    pub fn take(&mut self, gpu: &GpuContext) -> Vec<(f64, Vec<f32>)> {
        if self.pending.is_empty() {
            return Vec::new();
        }
        let submits = gpu.submits();
        gpu.submit("transfer");
        let row = 4 * self.columns;
        let values: Vec<f32> = if row > 0 {
            let bytes = read_mapped(gpu, &self.batch, (self.pending.len() * row) as u64);
            bytemuck::pod_collect_to_vec(&bytes)
        } else {
            Vec::new()
        };
        let rows = self.pending.len();
        tracing::info!(
            target: GAUGE_BATCH_TARGET,
            rows = rows as u64,
            submits = gpu.submits() - submits
        );
        self.pending
            .drain(..)
            .enumerate()
            .map(|(i, t)| (t, values[i * self.columns..(i + 1) * self.columns].to_vec()))
            .collect()
    }
}
