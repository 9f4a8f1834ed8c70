use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

/// Interaction: momentum (pressure, artificial viscosity, gravity) and continuity for
/// every fluid particle, against fluid and boundary neighbours.
pub struct Interact;

static INFO: SystemInfo = SystemInfo {
    name: "interact",
    category: Category::Pi,
    reads: &[
        Field::Position,
        Field::Velocity,
        Field::Density,
        Field::Pressure,
        Field::CellKey,
        Field::CellBegin,
    ],
    writes: &[Field::Acceleration, Field::DensityRate, Field::ViscMax],
};

impl System for Interact {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("interact", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let range = s.fluid_range();
        let p = &mut s.particles;
        let out = super::Rates {
            acc: &mut p.acc[range.clone()],
            drho: &mut p.drho[range.clone()],
            visc_max: &mut p.visc_max[range.clone()],
        };
        let cols = crate::neighbours::Columns {
            pos: &p.pos,
            vel: &p.vel,
            rho: &p.rho,
            press: &p.press,
            key: &p.key,
        };
        s.pairs += super::interact(&s.params, &s.grid, &s.cell_begin, &cols, range.start, out);
        Ok(())
    }
}
