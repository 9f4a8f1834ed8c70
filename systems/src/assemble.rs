use sluice_engine::scene::{HeightProbe, PressureProbe, Setup};
use sluice_engine::{Backend, Pipeline};

use crate::{
    bin::Bin, confine::Confine, exclude::Exclude, filter::Filter, integrate::Integrate,
    interact::Interact, probe::Probe, reduce::Reduce, reorder::Reorder, sort::Sort,
    tabulate::Tabulate,
};

/// The step, as DualSPHysics' `ComputeStep_Ver` writes it, one system a line. What the
/// scene does not need is not pushed at all.
pub fn assemble(setup: &Setup) -> Pipeline {
    let cpu = Backend::Cpu;
    let mut p = Pipeline::default();
    p.push(Bin, cpu);
    p.push(Sort::default(), cpu);
    p.push(Reorder::default(), cpu);
    p.push(Tabulate, cpu);
    let probe = Probe {
        heights: setup
            .world
            .query::<&HeightProbe>()
            .iter()
            .cloned()
            .collect(),
        pressures: setup
            .world
            .query::<&PressureProbe>()
            .iter()
            .cloned()
            .collect(),
        interval: setup.gauge_interval,
    };
    if !probe.heights.is_empty() || !probe.pressures.is_empty() {
        p.push(probe, cpu);
    }
    if let Some(every) = setup.shepard_every {
        p.push(Filter::new(every), cpu);
    }
    p.push(Interact::new(setup.xsph), cpu);
    if setup.boundary > 0 {
        p.push(Confine, cpu);
    }
    p.push(Reduce, cpu);
    p.push(Integrate { xsph: setup.xsph }, cpu);
    p.push(Exclude, cpu);
    p
}
