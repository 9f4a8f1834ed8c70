use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::physics::{density_for_pressure, gradient_factor, pressure, q_of, wendland};
use sluice_engine::{Grid, Lanes, Params};

use crate::lanes::{Wide, Widths, by_width};
use crate::neighbours::{hits, rows};

/// DualSPHysics' fixed threshold on the unscaled determinant of the corrected-kernel
/// matrix, below which the first-order correction is not trusted.
pub const DET_MIN: f32 = 1e-3;

/// DualSPHysics 5.4's bound on a ghost node's kernel sum `sum V_b W` below which its
/// fluid is too sparse for the corrected kernel: a ghost at the free surface.
pub const SPARSE: f32 = 0.1;

/// What a ghost node's interpolation reads: the constants, the cell table, the sorted
/// positions, and the densities from the first fluid particle (index `first_fluid`) on.
pub struct Fluid<'a> {
    pub p: &'a Params,
    pub grid: &'a Grid,
    pub cell_begin: &'a [u32],
    pub pos: &'a [Vec3],
    pub rho: &'a [f32],
    pub first_fluid: usize,
}

/// mDBC (PHYSICS.md): the density (and pressure) of each boundary particle
/// `0..bound_rho.len()` with a ghost offset, from the fluid around its ghost node.
/// Particles with no offset keep theirs: they stay dynamic boundary particles.
///
/// `lanes` picks the loop that sums a ghost's system: `Scalar` `Fluid::gather`, else
/// `lanes.rs`'s vector twin.
pub fn mirror(fluid: &Fluid, ghost: &[Vec3], bound: Bound, lanes: Lanes) {
    by_width(
        lanes,
        Mirror {
            fluid,
            ghost,
            bound,
        },
    )
}

struct Mirror<'a, 'b> {
    fluid: &'a Fluid<'b>,
    ghost: &'a [Vec3],
    bound: Bound<'a>,
}

impl Widths for Mirror<'_, '_> {
    type Output = ();

    fn scalar(self) {
        scalar(self.fluid, self.ghost, self.bound)
    }

    fn wide<S: Wide>(self, s: S) {
        super::lanes::mirror(s, self.fluid, self.ghost, self.bound)
    }
}

fn scalar(fluid: &Fluid, ghost: &[Vec3], bound: Bound) {
    bound
        .rho
        .par_iter_mut()
        .zip(bound.press.par_iter_mut())
        .zip(bound.drho.par_iter_mut())
        .enumerate()
        .for_each(|(k, ((rho, press), drho))| {
            let n = ghost[k];
            if n == Vec3::ZERO {
                return;
            }
            *rho = fluid.density_at(fluid.pos[k], n);
            *press = pressure(fluid.p, *rho);
            *drho = 0.0;
        });
}

/// The boundary's entries of the columns `mirror` writes. The density rate is set to 0:
/// the mirrored density holds through the step (the integrators still keep it at or
/// above rho0), as `confine` is not in an mDBC pipeline whose walls all have ghosts.
pub struct Bound<'a> {
    pub rho: &'a mut [f32],
    pub press: &'a mut [f32],
    pub drho: &'a mut [f32],
}

/// The 1 + dim system of the first-order corrected kernel at a ghost node, augmented
/// with its right-hand side: row 0 the kernel's, row 1 + j its derivative along axis j;
/// column 0 the density's, column 1 + i its gradient's along axis i, column 1 + dim the
/// sums of m W and m dW.
pub type System = [[f32; 5]; 4];

impl Fluid<'_> {
    /// Sums the corrected-kernel system over the fluid within 2h of the ghost node `g`.
    pub fn gather(&self, g: Vec3) -> System {
        let p = self.p;
        let four_h2 = 4.0 * p.h * p.h;
        let inv_h = 1.0 / p.h;
        let dim = p.dim as usize;
        let ncells = self.grid.ncells();
        let mut a = [[0.0f32; 5]; 4];
        // The ghost's own cell: it need not be the particle's.
        let cell = self.grid.coords(g);
        for (start, end) in rows(self.grid, self.cell_begin, cell, ncells) {
            for (b, dr, r2) in hits(self.pos, start, end, g, four_h2) {
                let q = q_of(r2, inv_h);
                let w = wendland(p, q);
                // dW/dx_g, with dr = g - r_b; and x_b - x_g = -dr.
                let grad = dr * gradient_factor(p, q);
                let v = p.mass / self.rho[b - self.first_fluid];
                let vw = v * w;
                a[0][0] += vw;
                a[0][dim + 1] += p.mass * w;
                for i in 0..dim {
                    a[0][i + 1] -= vw * dr[i];
                }
                for j in 0..dim {
                    let vg = v * grad[j];
                    a[j + 1][0] += vg;
                    a[j + 1][dim + 1] += p.mass * grad[j];
                    for i in 0..dim {
                        a[j + 1][i + 1] -= vg * dr[i];
                    }
                }
            }
        }
        a
    }

    /// The density of a boundary particle at `r` with ghost offset `n`.
    ///
    /// The ghost node's density comes from the first-order corrected kernel where
    /// `|det| >= DET_MIN`, else from the Shepard average (PHYSICS.md). Where the ghost's
    /// kernel sum is below `SPARSE` (a ghost at the free surface), the Shepard average
    /// kept at or above rho0. With no fluid near, rho0.
    ///
    /// Deviation from PHYSICS.md, measured: the ghost's density is carried back to the
    /// particle by the hydrostatic pressure step `-rho0 g . n`, not by the corrected
    /// density gradient. Extrapolating with the gradient, over levers of up to 5 dp for
    /// a third wall layer, amplifies the gradient's noise. On still water at dp 0.02
    /// with Verlet it grows into a standing wave: kinetic energy 0.01 at 0.5 s and 40
    /// at 1.5 s. With Symplectic it grows too, later. The hydrostatic step keeps
    /// kinetic energy at the 2011 scheme's level. DualSPHysics 5.4's mDBC2 clones the
    /// pressure this way, and the kernel-sum guard is its too.
    pub fn density_at(&self, r: Vec3, n: Vec3) -> f32 {
        self.density_from(self.gather(r + n), n)
    }

    /// `density_at` from the system `gather` summed at the ghost node of offset `n`.
    pub fn density_from(&self, mut a: System, n: Vec3) -> f32 {
        let p = self.p;
        let dim = p.dim as usize;
        let (shepard_num, shepard_den) = (a[0][dim + 1], a[0][0]);
        if shepard_den <= 0.0 {
            return p.rho0;
        }
        let ghost = if shepard_den < SPARSE {
            (shepard_num / shepard_den).max(p.rho0)
        } else if eliminate(&mut a, dim + 1).abs() >= DET_MIN {
            back_substitute(&a, dim + 1)[0]
        } else {
            shepard_num / shepard_den
        };
        let gravity = Vec3::from_slice(&p.gravity[..3]);
        density_for_pressure(p, pressure(p, ghost) - p.rho0 * gravity.dot(n))
    }
}

/// Gaussian elimination with partial pivoting of the `size` x `size` system (its
/// right-hand side in column `size`), in place, to upper triangular form; returns the
/// determinant. The GPU twin runs the same operations in the same order.
pub fn eliminate(a: &mut System, size: usize) -> f32 {
    let mut det = 1.0f32;
    for col in 0..size {
        let mut pivot = col;
        for row in col + 1..size {
            if a[row][col].abs() > a[pivot][col].abs() {
                pivot = row;
            }
        }
        if pivot != col {
            a.swap(pivot, col);
            det = -det;
        }
        let d = a[col][col];
        det *= d;
        if d == 0.0 {
            return 0.0;
        }
        for row in col + 1..size {
            let (upper, lower) = a.split_at_mut(row);
            let (pivot_row, target) = (&upper[col], &mut lower[0]);
            let f = target[col] / d;
            for (t, p) in target[col..=size].iter_mut().zip(&pivot_row[col..=size]) {
                *t -= f * p;
            }
        }
    }
    det
}

/// The solution of an eliminated system.
pub fn back_substitute(a: &System, size: usize) -> [f32; 4] {
    let mut x = [0.0f32; 4];
    for row in (0..size).rev() {
        let mut s = a[row][size];
        for k in row + 1..size {
            s -= a[row][k] * x[k];
        }
        x[row] = s / a[row][row];
    }
    x
}
