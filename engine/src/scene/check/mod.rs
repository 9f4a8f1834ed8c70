//! Every rule a scene must meet, in one place: on its fields (`input`) and on what the
//! stages derive from them (`derived`). The stages call these; none decides validity
//! itself.

mod derived;
mod input;
mod locate;

pub use derived::{MAX_CELLS, MAX_LATTICE_POINTS};
pub(super) use derived::{
    bodies_hold_particles, domain_span, grid, hydrostatic_start, lattice_points, out_of_memory,
    params, probe_point, smoothing_length, sound_speed, walls_inside,
};
pub(super) use input::{fields, invalid};
pub(super) use locate::position;
