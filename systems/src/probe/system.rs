use std::sync::Arc;

use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::gpu::GpuColumns;
use sluice_engine::scene::{ForceProbe, HeightProbe, PressureProbe, Setup};
use sluice_engine::{Field, Finish, Schedule, StepError, System, SystemInfo, View, declare};

use crate::link::Link;

/// Gauges: water heights (eq. 5), wall pressures (eq. 8, and fluid-side) and the forces
/// on bodies, sampled every gauge interval into the state's gauge log. Absent from a
/// scene without gauges.
pub struct Probe {
    pub heights: Vec<HeightProbe>,
    pub pressures: Vec<PressureProbe>,
    pub forces: Vec<ForceProbe>,
    pub interval: f64,
    info: SystemInfo,
    gpu: Option<super::ProbeGpu>,
    /// On a rank of a distributed run: a gauge point is read by the rank that owns it
    /// (0 elsewhere), a body's force summed over this rank's own particles, and
    /// `collect` sums the ranks' rows.
    link: Option<Arc<Link>>,
}

/// Axis letters of a force gauge's columns.
const AXES: [&str; 3] = ["x", "y", "z"];

impl Probe {
    /// The gauges of a built scene (its `HeightProbe` and `PressureProbe` entities).
    pub fn from_setup(setup: &Setup) -> Probe {
        let heights = setup
            .world
            .query::<&HeightProbe>()
            .iter()
            .cloned()
            .collect();
        let pressures = setup
            .world
            .query::<&PressureProbe>()
            .iter()
            .cloned()
            .collect();
        let forces = setup.world.query::<&ForceProbe>().iter().cloned().collect();
        Probe::new(heights, pressures, forces, setup.gauge_interval)
    }

    pub fn new(
        heights: Vec<HeightProbe>,
        pressures: Vec<PressureProbe>,
        forces: Vec<ForceProbe>,
        interval: f64,
    ) -> Probe {
        // A force gauge takes the pair terms of the momentum equation, which read the
        // velocities and pick the body's particles by id.
        let info = declare!("probe", Su, reads [Position, Density, Pressure, CellBegin],
            writes [Gauges], gpu)
        .reads_if(!forces.is_empty(), &[Field::Velocity, Field::Id]);
        Probe {
            heights,
            pressures,
            forces,
            interval,
            info,
            gpu: None,
            link: None,
        }
    }

    /// The gauges as one rank of a distributed run reads them (see `link`).
    pub fn on_rank(mut self, link: Arc<Link>) -> Probe {
        self.info = self.info.reads(&[Field::Order]);
        self.link = Some(link);
        self
    }

    /// Whether this process reads the gauge at `point`.
    fn reads(&self, point: Vec3) -> bool {
        self.link.as_ref().is_none_or(|l| {
            let d = l.cut();
            d.owner(point[d.axis]) == l.rank()
        })
    }

    /// Whether there is no gauge to sample (the scene then has no probe system).
    pub fn is_empty(&self) -> bool {
        self.heights.is_empty() && self.pressures.is_empty() && self.forces.is_empty()
    }

    /// Column names: each height gauge, then each pressure gauge twice (eq. 8 from the
    /// boundary particles, and `<name>_fluid`), then each force gauge's components
    /// (`<name>_Fx`, `<name>_Fy` and in 3D `<name>_Fz`).
    pub fn names(&self, dim: usize) -> Vec<String> {
        let mut names: Vec<String> = self.heights.iter().map(|g| g.name.clone()).collect();
        for g in &self.pressures {
            names.push(g.name.clone());
            names.push(format!("{}_fluid", g.name));
        }
        for g in &self.forces {
            names.extend(AXES[..dim].iter().map(|a| format!("{}_F{a}", g.name)));
        }
        names
    }
}

impl System for Probe {
    sluice_engine::declared!(field info);

    fn schedule(&self) -> Schedule {
        Schedule::Period(self.interval)
    }

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let (p, grid, cell_begin) = (v.params, v.grid, v.cell_begin.get());
        let c = super::Columns {
            pos: v.pos.get(),
            rho: v.rho.get(),
            press: v.press.get(),
        };
        let top = p.domain_max[p.dim as usize - 1];
        let mut row: Vec<f32> = self
            .heights
            .par_iter()
            .map(|g| match self.reads(g.at) {
                true => super::height(p, grid, cell_begin, &c, g.at, top),
                false => 0.0,
            })
            .collect();
        for g in &self.pressures {
            let (wall, fluid) = match self.reads(g.at) {
                true => (
                    super::boundary_pressure(p, grid, cell_begin, &c, g.at),
                    super::fluid_pressure(p, grid, cell_begin, &c, g.fluid_at),
                ),
                false => (0.0, 0.0),
            };
            row.extend([wall, fluid]);
        }
        if !self.forces.is_empty() {
            let halo: Vec<bool> = match &self.link {
                Some(l) => v.order.get()[..v.len]
                    .iter()
                    .map(|&o| l.is_halo(o))
                    .collect(),
                None => Vec::new(),
            };
            let body = super::BodyColumns {
                vel: v.vel.get(),
                id: v.id.get(),
                skip: &halo,
            };
            for g in &self.forces {
                let f = super::body_force(p, grid, cell_begin, &c, &body, &g.ids);
                row.extend_from_slice(&f.to_array()[..p.dim as usize]);
            }
        }
        let time = v.time;
        self.append(v, time, row);
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        if self.gpu.as_ref().is_some_and(|t| t.is_full()) {
            self.hand_over(v, g);
        }
        let twin = self.gpu.get_or_insert_with(|| {
            super::ProbeGpu::new(
                &g.ctx,
                &self.heights,
                &self.pressures,
                &self.forces,
                v.params,
            )
        });
        twin.sample(g, v.time);
        Ok(())
    }

    /// A batch filled this step is read back now, in the wait for the step's counters.
    fn finish_gpu(&mut self, v: &mut View, g: &GpuColumns) -> Result<Finish, StepError> {
        if self.gpu.as_ref().is_some_and(|t| t.is_full()) {
            self.hand_over(v, g);
        }
        Ok(Finish::Done)
    }

    fn flush_gpu(&mut self, v: &mut View, g: &GpuColumns) {
        self.hand_over(v, g);
    }
}

impl Probe {
    /// Appends one sample to the gauge log (naming its columns on the first).
    fn append(&self, v: &mut View, time: f64, row: Vec<f32>) {
        let log = v.gauges.get_mut();
        if log.names.is_empty() {
            log.names = self.names(v.params.dim as usize);
        }
        log.times.push(time);
        log.rows.push(row);
    }

    /// Appends the samples the GPU twin holds, in the order they were taken.
    fn hand_over(&mut self, v: &mut View, g: &GpuColumns) {
        let Some(twin) = &mut self.gpu else { return };
        for (time, row) in twin.take(&g.ctx) {
            self.append(v, time, row);
        }
    }
}
