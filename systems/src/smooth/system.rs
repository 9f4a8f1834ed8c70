use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

use crate::neighbours::Columns;

/// XSPH: the velocity fluid particles move with, smoothed towards their neighbours'.
/// Absent when the scene switches it off.
pub struct Smooth;

static INFO: SystemInfo = SystemInfo {
    name: "smooth",
    category: Category::Pi,
    reads: &[
        Field::Position,
        Field::Velocity,
        Field::Density,
        Field::CellKey,
        Field::CellBegin,
    ],
    writes: &[Field::MoveVelocity],
};

impl System for Smooth {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("smooth", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let range = s.fluid_range();
        let p = &mut s.particles;
        let cols = Columns {
            pos: &p.pos,
            vel: &p.vel,
            rho: &p.rho,
            press: &p.press,
            key: &p.key,
        };
        super::smooth(
            &s.params,
            &s.grid,
            &s.cell_begin,
            &cols,
            range.start,
            &mut p.vel_move[range],
        );
        Ok(())
    }
}
