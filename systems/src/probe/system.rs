use rayon::prelude::*;
use sluice_engine::gpu::GpuColumns;
use sluice_engine::scene::{HeightProbe, PressureProbe, Setup};
use sluice_engine::{
    Category, Field, Schedule, SimState, StepError, System, SystemInfo, system_span,
};

use crate::neighbours::Columns;

/// Gauges: water heights (eq. 5) and wall pressures (eq. 8, and fluid-side) sampled
/// every gauge interval into the state's gauge log. Absent from a scene without gauges.
pub struct Probe {
    pub heights: Vec<HeightProbe>,
    pub pressures: Vec<PressureProbe>,
    pub interval: f64,
    gpu: Option<super::ProbeGpu>,
}

static INFO: SystemInfo = SystemInfo {
    name: "probe",
    category: Category::Su,
    reads: &[
        Field::Position,
        Field::Density,
        Field::Pressure,
        Field::CellKey,
        Field::CellBegin,
    ],
    writes: &[],
};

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
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("probe", INFO.category)
    }

    fn schedule(&self) -> Schedule {
        Schedule::Period(self.interval)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        if s.gauges.names.is_empty() {
            s.gauges.names = self.names();
        }
        let p = &s.particles;
        let c = Columns::of(p);
        let top = s.params.domain_max[s.params.dim as usize - 1];
        let mut row: Vec<f32> = self
            .heights
            .par_iter()
            .map(|g| super::height(&s.params, &s.grid, &s.cell_begin, &c, g.at, top))
            .collect();
        for g in &self.pressures {
            row.push(super::boundary_pressure(
                &s.params,
                &s.grid,
                &s.cell_begin,
                &c,
                g.at,
            ));
            row.push(super::fluid_pressure(
                &s.params,
                &s.grid,
                &s.cell_begin,
                &c,
                g.fluid_at,
            ));
        }
        s.gauges.times.push(s.time);
        s.gauges.rows.push(row);
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        if s.gauges.names.is_empty() {
            s.gauges.names = self.names();
        }
        let twin = self.gpu.get_or_insert_with(|| {
            super::ProbeGpu::new(&g.ctx, &self.heights, &self.pressures, &s.params)
        });
        let columns = g.columns_for(super::BINDINGS);
        let row = twin.sample(&g.ctx, columns);
        s.gauges.times.push(s.time);
        s.gauges.rows.push(row);
        Ok(())
    }
}
