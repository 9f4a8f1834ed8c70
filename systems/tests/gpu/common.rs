//! What the GPU parity tests share: an adapter (or a SKIPPED line), a moving scene's
//! state, one system run as a one-stage pipeline, and the measures of difference
//! between a CPU and a GPU column.

use glam::Vec3;
use sluice_engine::gpu::{GpuColumns, GpuContext};
use sluice_engine::scene::{self, Setup};
use sluice_engine::{
    Backend, Field, Grid, Kind, Particles, Pipeline, SimState, Simulation, StepError, System,
    run_alone,
};
use sluice_systems::{bin::Bin, reorder::Reorder, sort::Sort, tabulate::Tabulate};

/// The adapter, or `None` after a visible SKIPPED line; with SLUICE_REQUIRE_GPU set, no
/// adapter is a failure.
pub fn gpu(test: &str) -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(g) => Some(g),
        Err(e) if std::env::var_os("SLUICE_REQUIRE_GPU").is_some() => {
            panic!("{test}: SLUICE_REQUIRE_GPU is set and {e}")
        }
        Err(e) => {
            println!("SKIPPED {test}: {e}");
            None
        }
    }
}

/// A 2D dam break (dp 0.01) and a 3D one with a box (dp 0.025), as scene texts.
pub const DAM_2D: &str =
    "Scene(name: \"p2\", dimension: 2, domain: (min: [-0.05, -0.05], max: [1.65, 1.2]),
    resolution: Dp(0.01), bodies: [Tank(min: [0.0, 0.0], max: [1.6, 0.7]),
    Fluid(min: [0.0, 0.0], max: [0.4, 0.3])], run: (end_time: 1.0))";
pub const DAM_3D: &str = "Scene(name: \"p3\", dimension: 3,
    domain: (min: [-0.05, -0.05, -0.05], max: [0.85, 0.35, 0.6]), resolution: Dp(0.025),
    bodies: [Tank(min: [0.0, 0.0, 0.0], max: [0.8, 0.3, 0.5]),
    Solid(min: [0.5, 0.1, 0.0], max: [0.6, 0.2, 0.1]),
    Fluid(min: [0.0, 0.0, 0.0], max: [0.25, 0.3, 0.3])], run: (end_time: 1.0))";

/// Both dam breaks with a name and how many CPU steps bring each to mid-run.
pub const DAMS: [(&str, &str, usize); 2] = [("2D", DAM_2D, 50), ("3D", DAM_3D, 20)];

/// A scene text built (a test's scene is valid).
pub fn setup(text: &str) -> Setup {
    let path = std::path::Path::new("parity.ron");
    scene::build(&scene::parse(path, text).unwrap(), path).unwrap()
}

/// A scene as built, with the pipeline `assemble` makes for it.
pub fn assembled(text: &str) -> Simulation {
    let setup = setup(text);
    let pipeline = sluice_systems::assemble(&setup);
    Simulation {
        state: setup.state,
        pipeline,
    }
}

/// The state after `steps` of `sim`'s steps, with its neighbour list rebuilt (mDBC's
/// ghost offsets, where the scene has them, permuted with the rest).
pub fn moved(mut sim: Simulation, steps: usize) -> SimState {
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let mut s = sim.state;
    let ghost = !s.particles.ghost.is_empty();
    run_alone(&mut Bin::default(), &mut s).unwrap();
    run_alone(&mut Sort::default(), &mut s).unwrap();
    run_alone(&mut Reorder::new(ghost), &mut s).unwrap();
    run_alone(&mut Tabulate::default(), &mut s).unwrap();
    s
}

/// A scene's state after `steps` CPU steps, with its neighbour list rebuilt.
pub fn moving_state(text: &str, steps: usize) -> SimState {
    moved(assembled(text), steps)
}

/// A state of the 2D dam break's constants holding `particles` alone on `grid`, with
/// no order and no cell table yet: for a system that needs only some columns.
pub fn bare_state(grid: Grid, particles: Particles) -> SimState {
    let mut s = setup(DAM_2D).state;
    s.grid = grid;
    s.particles = particles;
    s.order.clear();
    s.cell_begin.clear();
    s
}

/// `n` keys below `nkeys` drawn from about n / 20 distinct values (so most keys repeat,
/// and long runs of keys go unused), always including 0 and nkeys - 1.
pub fn repeating_keys(rng: &mut impl rand::Rng, n: usize, nkeys: u32) -> Vec<u32> {
    let values: Vec<u32> = (0..(n / 20).max(1))
        .map(|_| rng.random_range(0..nkeys))
        .chain([0, nkeys - 1])
        .collect();
    (0..n)
        .map(|_| values[rng.random_range(0..values.len())])
        .collect()
}

/// A state holding only `keys`, on a row of cells with room for keys below `nkeys`,
/// and a cell table of `nkeys + 1` entries no system has written (`u32::MAX`). A grid
/// has an odd key count (two per cell and the excluded one), so the sort takes an even
/// `nkeys` as one more: that adds a digit pass only where `nkeys` is a power of two.
pub fn keyed(keys: &[u32], nkeys: u32) -> SimState {
    let grid = Grid {
        origin: Vec3::ZERO,
        cell: 1.0,
        inv_cell: 1.0,
        dims: [(nkeys / 2).max(1), 1, 1],
    };
    // Unique ids in no order (an odd multiplier permutes the u32s), so that the sort's
    // order within a key by id has work to do.
    let id = (0..keys.len() as u32)
        .map(|i| i.wrapping_mul(0x9e37_79b1))
        .collect();
    let particles = Particles {
        pos: vec![Vec3::ZERO; keys.len()],
        key: keys.to_vec(),
        id,
        ..Particles::default()
    };
    let mut s = bare_state(grid, particles);
    s.cell_begin = vec![u32::MAX; nkeys as usize + 1];
    s
}

/// One system as a one-stage pipeline on one backend, kept from run to run: its twin's
/// own buffers then serve states of different sizes, as a run's do after exclusions.
pub struct OneStage {
    pipeline: Pipeline,
}

impl OneStage {
    /// `system` on `backend` (on `gpu` for the GPU).
    pub fn new(
        system: impl System + 'static,
        backend: Backend,
        gpu: Option<GpuContext>,
    ) -> OneStage {
        let mut pipeline = Pipeline::default();
        pipeline.push(system, backend);
        if let Some(gpu) = gpu {
            pipeline.set_gpu(GpuColumns::new(gpu));
        }
        OneStage { pipeline }
    }

    /// `system` on the GPU, or `None` after `test`'s SKIPPED line.
    pub fn on_gpu(test: &str, system: impl System + 'static) -> Option<OneStage> {
        let ctx = gpu(test)?;
        Some(OneStage::new(system, Backend::Gpu, Some(ctx)))
    }

    /// `state` after the stage, with every column brought back to the host: the stage
    /// runs as a whole run's executor would run it. The state's columns are uploaded
    /// afresh (the GPU's copies are of the last state the stage ran on).
    pub fn run(&mut self, state: &SimState) -> Result<SimState, StepError> {
        let mut s = state.clone();
        let info = self.pipeline.stages()[0].system.info();
        let fields: Vec<Field> = info.reads.iter().chain(&info.writes).copied().collect();
        self.pipeline.host_mut(&mut s, &fields);
        let ran = self.pipeline.run(&mut s);
        self.pipeline.sync(&mut s);
        ran.map(|()| s)
    }
}

/// `state` after `system` alone, as a one-stage pipeline on `backend` (on `gpu` for
/// the GPU), with every column brought back to the host.
pub fn one_stage(
    system: impl System + 'static,
    backend: Backend,
    state: &SimState,
    gpu: Option<GpuContext>,
) -> Result<SimState, StepError> {
    OneStage::new(system, backend, gpu).run(state)
}

/// The largest difference between two columns, relative to the largest magnitude.
pub fn relative_gap(a: &[f32], b: &[f32]) -> f32 {
    let scale = a.iter().fold(0f32, |m, x| m.max(x.abs())).max(1e-30);
    a.iter().zip(b).fold(0f32, |m, (x, y)| m.max((x - y).abs())) / scale
}

pub fn flat(v: &[Vec3]) -> Vec<f32> {
    v.iter().flat_map(|x| x.to_array()).collect()
}

/// A column by name, the CPU's and the GPU's, and the bound of their relative gap.
pub type Compared = (&'static str, Vec<f32>, Vec<f32>, f32);

/// Positions, velocities and densities within 1e-6 of their largest magnitude, and
/// pressures within 1e-5 (the EOS's `pow` is not correctly rounded): what a time
/// integrator's few multiply-adds per particle, which WGSL may fuse, allow.
pub fn motion(c: &Particles, g: &Particles) -> Vec<Compared> {
    vec![
        ("pos", flat(&c.pos), flat(&g.pos), 1e-6),
        ("vel", flat(&c.vel), flat(&g.vel), 1e-6),
        ("rho", c.rho.clone(), g.rho.clone(), 1e-6),
        ("press", c.press.clone(), g.press.clone(), 1e-5),
    ]
}

/// Asserts each column's relative gap is within its bound.
pub fn assert_within(what: &str, columns: &[Compared]) {
    for (column, a, b, bound) in columns {
        let gap = relative_gap(a, b);
        assert!(gap <= *bound, "{what}: {column} apart by {gap}");
    }
}

/// Asserts the boundary particles of `before` have not moved on the GPU and, with
/// `density`, that the GPU left none of them below rho0.
pub fn assert_boundary_held(what: &str, before: &SimState, g: &Particles, density: bool) {
    for (i, k) in before.particles.kind.iter().enumerate() {
        if *k == Kind::BOUNDARY {
            assert_eq!(
                g.pos[i], before.particles.pos[i],
                "{what}: boundary {i} moved"
            );
            if density {
                assert!(
                    g.rho[i] >= before.params.rho0,
                    "{what}: boundary {i} below rho0"
                );
            }
        }
    }
}

/// Asserts the GPU counted the CPU's pairs, more than `least`: one pair could only
/// flip where its r^2 lies within an ulp of 4h^2 (the GPU may fuse the multiply-adds of
/// r^2).
pub fn assert_same_pairs(name: &str, cpu: u64, gpu: u64, least: u64) {
    assert!(cpu > least, "{name}: too few pairs ({cpu})");
    assert!(
        cpu.abs_diff(gpu) <= cpu / 100_000,
        "{name}: pairs {cpu} vs {gpu}"
    );
}

/// Asserts two integer tables are the same, entry for entry, naming the first that
/// differs.
pub fn assert_same_entries(case: &str, cpu: &[u32], gpu: &[u32]) {
    assert_eq!(gpu.len(), cpu.len(), "{case}: length");
    let differ = (0..cpu.len()).filter(|&i| cpu[i] != gpu[i]).count();
    assert_eq!(
        differ,
        0,
        "{case}: {differ} of {} entries differ, first at {:?}",
        cpu.len(),
        (0..cpu.len()).find(|&i| cpu[i] != gpu[i])
    );
}
