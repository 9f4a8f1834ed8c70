//! The cell-linked list's grid over the domain box.
//!
//! Deviation from PHYSICS.md (cells of side 2h, 3^dim neighbour cells): cells are of side
//! 2h / `REACH` and a particle visits `(2 REACH + 1)^dim` cells. With REACH = 2 (cells of
//! side h, as DualSPHysics' `CellMode=h`) the candidates checked per particle in 3D fall
//! from 27 (2h)^3 to 125 h^3, 58% as many, for the same pairs.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::particles::Kind;

/// Cells visited on each side of a particle's own cell.
pub const REACH: u32 = 2;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub origin: Vec3,
    pub cell: f32,
    /// 1 / cell: binning multiplies, on the CPU and the GPU alike, so both round the
    /// same way (WGSL's division is not correctly rounded).
    pub inv_cell: f32,
    /// Cells per axis; the third is 1 in 2D.
    pub dims: [u32; 3],
}

impl Grid {
    /// A grid for interaction radius `support` (2h).
    pub fn new(min: Vec3, max: Vec3, support: f32, dim: u32) -> Grid {
        let cell = support / REACH as f32;
        let n = |i: usize| (((max[i] - min[i]) / cell).ceil() as u32).max(1);
        Grid {
            origin: min,
            cell,
            inv_cell: 1.0 / cell,
            dims: [n(0), n(1), if dim == 2 { 1 } else { n(2) }],
        }
    }

    pub fn ncells(&self) -> u32 {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Number of sort keys: every cell once for boundary particles, once for fluid ones,
    /// and one last key for excluded particles.
    pub fn nkeys(&self) -> u32 {
        2 * self.ncells() + 1
    }

    /// Cell coordinates of a point, clamped into the grid (a particle exactly on the far
    /// face of the domain belongs to the last cell).
    #[inline(always)]
    pub fn coords(&self, p: Vec3) -> [u32; 3] {
        let c = (p - self.origin) * self.inv_cell;
        let clamp = |v: f32, n: u32| (v.max(0.0) as u32).min(n - 1);
        [
            clamp(c.x, self.dims[0]),
            clamp(c.y, self.dims[1]),
            clamp(c.z, self.dims[2]),
        ]
    }

    #[inline(always)]
    pub fn linear(&self, c: [u32; 3]) -> u32 {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    #[inline(always)]
    pub fn unlinear(&self, cell: u32) -> [u32; 3] {
        let x = cell % self.dims[0];
        let yz = cell / self.dims[0];
        [x, yz % self.dims[1], yz / self.dims[1]]
    }

    /// Sort key: boundary particles first (key = cell), then fluid (ncells + cell), then
    /// the excluded. Each kind is then contiguous, and so is every row of cells within it.
    #[inline(always)]
    pub fn key(&self, kind: Kind, p: Vec3) -> u32 {
        match kind {
            Kind::BOUNDARY => self.linear(self.coords(p)),
            Kind::FLUID => self.ncells() + self.linear(self.coords(p)),
            _ => 2 * self.ncells(),
        }
    }
}

/// The grid as the shaders see it (`Grid` in `shaders/common/params.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GridUniform {
    pub origin: [f32; 4],
    pub dims: [u32; 4],
    pub inv_cell: f32,
    pub ncells: u32,
    /// Particles to process.
    pub count: u32,
    /// Cells visited on each side of a particle's cell (`REACH`).
    pub reach: u32,
}

impl Grid {
    pub fn uniform(&self, count: u32) -> GridUniform {
        GridUniform {
            origin: [self.origin.x, self.origin.y, self.origin.z, 0.0],
            dims: [self.dims[0], self.dims[1], self.dims[2], 0],
            inv_cell: self.inv_cell,
            ncells: self.ncells(),
            count,
            reach: REACH,
        }
    }
}
