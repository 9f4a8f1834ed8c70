//! The particle store: structure of arrays, one contiguous `Vec` per field.
//!
//! Every element type is `bytemuck::Pod`, so a field is uploaded to a GPU buffer as the
//! bytes it already is. Positions and velocities are 3-vectors in 2D too (the third
//! component stays 0), so one code path serves both dimensions.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::access::ColumnMut;
use crate::field::Field;

/// What a particle is. `Excluded` marks a fluid particle that left the computation this
/// step; the next sort moves it past the end of the active range and drops it.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Pod, Zeroable)]
pub struct Kind(pub u32);

impl Kind {
    pub const BOUNDARY: Kind = Kind(0);
    pub const FLUID: Kind = Kind(1);
    pub const EXCLUDED: Kind = Kind(2);
}

/// `Particles::bytes` and `Particles::column_mut` from one list of the columns: each
/// field's column, and its element type as a `ColumnMut` variant.
macro_rules! columns {
    ($($field:ident => $name:ident: $variant:ident,)*) => {
        /// The bytes of the column of particle field `f`: what a GPU twin that adds
        /// particles uploads after its own.
        ///
        /// # Panics
        /// If `f` is not a particle column.
        pub fn bytes(&self, f: Field) -> &[u8] {
            match f {
                $(Field::$field => bytemuck::cast_slice(&self.$name),)*
                other => panic!("`{other}` is not a particle column"),
            }
        }

        /// The column of particle field `f`, typed.
        ///
        /// # Panics
        /// If `f` is not a particle column.
        pub fn column_mut(&mut self, f: Field) -> ColumnMut<'_> {
            match f {
                $(Field::$field => ColumnMut::$variant(&mut self.$name),)*
                other => panic!("`{other}` is not a particle column"),
            }
        }
    };
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    pub pos: Vec<Vec3>,
    pub vel: Vec<Vec3>,
    /// Velocity at step n-1, for the Verlet scheme; v^n within a Symplectic step, which
    /// its predictor saves and its corrector reads.
    pub vel_prev: Vec<Vec3>,
    pub rho: Vec<f32>,
    /// Density at step n-1, for the Verlet scheme; rho^n within a Symplectic step.
    pub rho_prev: Vec<f32>,
    /// Always the equation of state of `rho`: whoever writes `rho` writes it too.
    pub press: Vec<f32>,
    pub kind: Vec<Kind>,
    pub id: Vec<u32>,
    /// Sort key: cell index, offset by kind (see `Grid::key`).
    pub key: Vec<u32>,
    /// dv/dt, gravity included (fluid particles).
    pub acc: Vec<Vec3>,
    /// drho/dt (all particles).
    pub drho: Vec<f32>,
    /// Largest |v_ab . r_ab| / (r^2 + eta^2) over the particle's pairs, for the dt.
    pub visc_max: Vec<f32>,
    /// XSPH-corrected velocity the particle moves with (only when XSPH is on).
    pub vel_move: Vec<Vec3>,
    /// r^n within a Symplectic step (only with Symplectic): the predictor saves it and the
    /// corrector reads it before the next sort, so `reorder` need not permute it.
    pub pos_prev: Vec<Vec3>,
    /// N_k, from a boundary particle to its ghost node across the wall (zero for fluid
    /// particles and for boundary particles that stay dynamic); only with mDBC. Fixed
    /// from the scene's geometry, it follows its particle through every sort.
    pub ghost: Vec<Vec3>,
    /// The no-penetration correction `deflect` writes for the step's update (only with
    /// `physics.no_penetration`); a transient, as `acc`.
    pub deflection: Vec<Vec3>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Appends a particle at rest.
    pub fn push(&mut self, kind: Kind, pos: Vec3, rho: f32, press: f32) {
        let id = self.pos.len() as u32;
        self.pos.push(pos);
        self.vel.push(Vec3::ZERO);
        self.vel_prev.push(Vec3::ZERO);
        self.rho.push(rho);
        self.rho_prev.push(rho);
        self.press.push(press);
        self.kind.push(kind);
        self.id.push(id);
    }

    /// Sizes the per-step fields to the particle count (they hold no state between
    /// steps): `vel_move` with XSPH, `deflection` with the no-penetration correction.
    pub fn size_transients(&mut self, xsph: bool, deflection: bool) {
        let n = self.len();
        self.key.resize(n, 0);
        self.acc.resize(n, Vec3::ZERO);
        self.drho.resize(n, 0.0);
        self.visc_max.resize(n, 0.0);
        if xsph {
            self.vel_move.resize(n, Vec3::ZERO);
        }
        if deflection {
            self.deflection.resize(n, Vec3::ZERO);
        }
    }

    columns! {
        Position => pos: Vec3,
        Velocity => vel: Vec3,
        VelocityPrev => vel_prev: Vec3,
        Density => rho: F32,
        DensityPrev => rho_prev: F32,
        Pressure => press: F32,
        Kind => kind: Kind,
        Id => id: U32,
        CellKey => key: U32,
        Acceleration => acc: Vec3,
        DensityRate => drho: F32,
        ViscMax => visc_max: F32,
        MoveVelocity => vel_move: Vec3,
        PositionPrev => pos_prev: Vec3,
        GhostOffset => ghost: Vec3,
        Deflection => deflection: Vec3,
    }

    /// The bytes of the column of particle field `f`, to download into.
    ///
    /// # Panics
    /// If `f` is not a particle column.
    pub fn bytes_mut(&mut self, f: Field) -> &mut [u8] {
        self.column_mut(f).into_bytes()
    }

    /// Makes the column of particle field `f` hold the elements `bytes` is (a whole
    /// number of them): a parcel's column as a GPU twin downloaded it.
    pub fn set_bytes(&mut self, f: Field, bytes: &[u8]) {
        match self.column_mut(f) {
            ColumnMut::Vec3(c) => *c = bytemuck::pod_collect_to_vec(bytes),
            ColumnMut::F32(c) => *c = bytemuck::pod_collect_to_vec(bytes),
            ColumnMut::U32(c) => *c = bytemuck::pod_collect_to_vec(bytes),
            ColumnMut::Kind(c) => *c = bytemuck::pod_collect_to_vec(bytes),
        }
    }

    /// Gives the columns `fields` `n` particles each: the host's side of a GPU twin
    /// that changed the count on the GPU, whose copy is then the current one (the
    /// host's values are stale until the executor downloads them).
    pub fn resize(&mut self, fields: &[Field], n: usize) {
        for &f in fields {
            match self.column_mut(f) {
                ColumnMut::Vec3(c) => c.resize(n, Vec3::ZERO),
                ColumnMut::F32(c) => c.resize(n, 0.0),
                ColumnMut::U32(c) => c.resize(n, 0),
                ColumnMut::Kind(c) => c.resize(n, Kind::EXCLUDED),
            }
        }
    }

    /// Drops every particle from index `n` on (the excluded ones, after a sort).
    pub fn truncate(&mut self, n: usize) {
        self.pos.truncate(n);
        self.vel.truncate(n);
        self.vel_prev.truncate(n);
        self.rho.truncate(n);
        self.rho_prev.truncate(n);
        self.press.truncate(n);
        self.kind.truncate(n);
        self.id.truncate(n);
        self.key.truncate(n);
        self.acc.truncate(n);
        self.drho.truncate(n);
        self.visc_max.truncate(n);
        if !self.vel_move.is_empty() {
            self.vel_move.truncate(n);
        }
        if !self.pos_prev.is_empty() {
            self.pos_prev.truncate(n);
        }
        if !self.ghost.is_empty() {
            self.ghost.truncate(n);
        }
        if !self.deflection.is_empty() {
            self.deflection.truncate(n);
        }
    }

    /// The persistent columns of the particles at `which`, in that order (the per-step
    /// columns left empty): a parcel for another rank (`parcel`).
    pub fn take(&self, which: &[usize]) -> Particles {
        fn pick<T: Copy>(column: &[T], which: &[usize]) -> Vec<T> {
            if column.is_empty() {
                return Vec::new();
            }
            which.iter().map(|&i| column[i]).collect()
        }
        Particles {
            pos: pick(&self.pos, which),
            vel: pick(&self.vel, which),
            vel_prev: pick(&self.vel_prev, which),
            rho: pick(&self.rho, which),
            rho_prev: pick(&self.rho_prev, which),
            press: pick(&self.press, which),
            kind: pick(&self.kind, which),
            id: pick(&self.id, which),
            ghost: pick(&self.ghost, which),
            ..Particles::default()
        }
    }

    /// Appends the persistent columns of `parcel`, and sizes the per-step columns this
    /// store keeps (keys, rates, XSPH's velocity, Symplectic's r^n) to the new count:
    /// their values are whatever the next step writes.
    pub fn append(&mut self, parcel: &Particles) {
        self.pos.extend_from_slice(&parcel.pos);
        self.vel.extend_from_slice(&parcel.vel);
        self.vel_prev.extend_from_slice(&parcel.vel_prev);
        self.rho.extend_from_slice(&parcel.rho);
        self.rho_prev.extend_from_slice(&parcel.rho_prev);
        self.press.extend_from_slice(&parcel.press);
        self.kind.extend_from_slice(&parcel.kind);
        self.id.extend_from_slice(&parcel.id);
        self.ghost.extend_from_slice(&parcel.ghost);
        let n = self.len();
        self.key.resize(n, 0);
        self.acc.resize(n, Vec3::ZERO);
        self.drho.resize(n, 0.0);
        self.visc_max.resize(n, 0.0);
        if !self.vel_move.is_empty() {
            self.vel_move.resize(n, Vec3::ZERO);
        }
        if !self.pos_prev.is_empty() {
            self.pos_prev.resize(n, Vec3::ZERO);
        }
        if !self.deflection.is_empty() {
            self.deflection.resize(n, Vec3::ZERO);
        }
    }

    /// Keeps the particles whose `keep` is true, in their order, in every column: a rank
    /// drops its halo and the particles that left its slab.
    pub fn retain(&mut self, keep: &[bool]) {
        fn column<T: Copy>(c: &mut Vec<T>, keep: &[bool]) {
            if c.is_empty() {
                return;
            }
            let mut k = keep.iter();
            c.retain(|_| *k.next().expect("one flag per particle"));
        }
        assert_eq!(keep.len(), self.len(), "retain: one flag per particle");
        column(&mut self.pos, keep);
        column(&mut self.vel, keep);
        column(&mut self.vel_prev, keep);
        column(&mut self.rho, keep);
        column(&mut self.rho_prev, keep);
        column(&mut self.press, keep);
        column(&mut self.kind, keep);
        column(&mut self.id, keep);
        column(&mut self.key, keep);
        column(&mut self.acc, keep);
        column(&mut self.drho, keep);
        column(&mut self.visc_max, keep);
        column(&mut self.vel_move, keep);
        column(&mut self.pos_prev, keep);
        column(&mut self.ghost, keep);
        column(&mut self.deflection, keep);
    }

    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Heap bytes held by the store (capacity, not length).
    pub fn heap_bytes(&self) -> usize {
        fn b<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        b(&self.pos)
            + b(&self.vel)
            + b(&self.vel_prev)
            + b(&self.rho)
            + b(&self.rho_prev)
            + b(&self.press)
            + b(&self.kind)
            + b(&self.id)
            + b(&self.key)
            + b(&self.acc)
            + b(&self.drho)
            + b(&self.visc_max)
            + b(&self.vel_move)
            + b(&self.pos_prev)
            + b(&self.ghost)
            + b(&self.deflection)
    }
}
