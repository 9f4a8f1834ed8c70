//! The stages up to the build, in order: check the fields, derive the geometry, place
//! the bodies on the lattice and count their particles, derive the physics. Each
//! refuses what it cannot go on from; what comes out of the last is a scene that
//! builds unless memory runs out or the hydrostatic start overflows.

use std::path::Path;

use super::check::{bodies_hold_particles, fields};
use super::derive::{self, Constants, Geometry};
use super::entities::{HeightProbe, PressureProbe};
use super::lattice::{Counts, Placement, place};
use super::model::Scene;
use crate::error::SceneError;

/// What a valid scene asks of the builder, known before any particle is placed.
#[derive(Clone, Debug, PartialEq)]
pub struct Footprint {
    pub dp: f32,
    pub h: f32,
    /// Lattice points the bodies' boxes span, walls' layers included: what the builder
    /// visits, and a bound on the particles it makes.
    pub lattice_points: u64,
    /// Cells of the neighbour-list grid.
    pub cells: u64,
    /// The particles the build will make: of each body, in the scene's order, and in
    /// all.
    pub per_body: Vec<usize>,
    pub fluid: usize,
    pub boundary: usize,
}

impl Footprint {
    pub fn particles(&self) -> usize {
        self.fluid + self.boundary
    }
}

/// Everything the stages work out for the build.
pub(super) struct Prepared {
    pub geometry: Geometry,
    pub placement: Placement,
    pub counts: Counts,
    pub physics: Constants,
    pub probes: (Vec<HeightProbe>, Vec<PressureProbe>),
}

impl Prepared {
    pub fn footprint(&self) -> Footprint {
        Footprint {
            dp: self.geometry.dp,
            h: self.geometry.h,
            lattice_points: self.placement.lattice_points,
            cells: self.geometry.cells,
            per_body: self.counts.per_body.clone(),
            fluid: self.counts.fluid,
            boundary: self.counts.boundary,
        }
    }
}

pub(super) fn prepare(scene: &Scene, path: &Path) -> Result<Prepared, SceneError> {
    fields(scene, path)?;
    let dp = derive::spacing(scene, path)?;
    let placement = place(scene, path, dp)?;
    let geometry = Geometry::new(scene, path, dp)?;
    let counts = placement.count(scene);
    bodies_hold_particles(scene, path, dp, &counts.per_body)?;
    let physics = Constants::new(scene, path, &geometry, &counts)?;
    let probes = derive::probes(scene, path, &geometry, &physics)?;
    Ok(Prepared {
        geometry,
        placement,
        counts,
        physics,
        probes,
    })
}

/// Checks a scene and sizes what building it asks for, particle counts included,
/// without placing a particle, so that a caller can tell the cost of a build before
/// paying for it. Every limit on memory is enforced here, before anything is
/// allocated; `build` runs the same stages first.
pub fn check(scene: &Scene, path: &Path) -> Result<Footprint, SceneError> {
    prepare(scene, path).map(|p| p.footprint())
}
