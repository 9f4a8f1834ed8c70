use rayon::prelude::*;
use sluice_engine::gpu::GpuColumns;
use sluice_engine::scene::{HeightProbe, PressureProbe, Setup};
use sluice_engine::{Finish, Schedule, StepError, System, View};

/// Gauges: water heights (eq. 5) and wall pressures (eq. 8, and fluid-side) sampled
/// every gauge interval into the state's gauge log. Absent from a scene without gauges.
pub struct Probe {
    pub heights: Vec<HeightProbe>,
    pub pressures: Vec<PressureProbe>,
    pub interval: f64,
    gpu: Option<super::ProbeGpu>,
}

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
        Probe::new(heights, pressures, setup.gauge_interval)
    }

    pub fn new(heights: Vec<HeightProbe>, pressures: Vec<PressureProbe>, interval: f64) -> Probe {
        Probe {
            heights,
            pressures,
            interval,
            gpu: None,
        }
    }

    /// Column names: each height gauge, then each pressure gauge twice (eq. 8 from the
    /// boundary particles, and `<name>_fluid`).
    pub fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.heights.iter().map(|g| g.name.clone()).collect();
        for g in &self.pressures {
            names.push(g.name.clone());
            names.push(format!("{}_fluid", g.name));
        }
        names
    }
}

impl System for Probe {
    sluice_engine::declared!("probe", Su, reads [Position, Density, Pressure, CellBegin],
        writes [Gauges], gpu);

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
            .map(|g| super::height(p, grid, cell_begin, &c, g.at, top))
            .collect();
        for g in &self.pressures {
            row.push(super::boundary_pressure(p, grid, cell_begin, &c, g.at));
            row.push(super::fluid_pressure(p, grid, cell_begin, &c, g.fluid_at));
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
            super::ProbeGpu::new(&g.ctx, &self.heights, &self.pressures, v.params)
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
            log.names = self.names();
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
