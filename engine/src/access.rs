//! What a system may touch: a view of the state built from its declaration.
//!
//! A system's `run_cpu` gets a [`View`], not the state: read-only access to the fields it
//! declares it reads, mutable access to those it declares it writes, and nothing else. The
//! GPU residency tracker decides which copy of a field is current from the same
//! declaration, so a system that reached past it would read stale data on a mixed
//! pipeline without any error; through the view it fails at once, naming the system and
//! the field. Every run of every system goes through a view, so the whole test suite
//! checks every declaration against its code.

use std::cell::Cell;
use std::ops::Range;

use glam::Vec3;

use crate::field::Field;
use crate::grid::Grid;
use crate::params::Params;
use crate::particles::Kind;
use crate::state::{Exclusion, GaugeLog, RunStats, SimState};
use crate::system::SystemInfo;

enum Slot<'a, T> {
    Absent,
    Read(&'a T),
    Write(&'a mut T),
    /// A value the view holds for the executor to apply after the run (the live count).
    Kept(T),
}

/// One field of a view, as its system declared it: absent, readable or writable.
pub struct Access<'a, T> {
    system: &'static str,
    field: Field,
    slot: Slot<'a, T>,
    used: Cell<Use>,
}

/// How a system used a field during one run: what an audit compares with its declaration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Use {
    pub read: bool,
    pub written: bool,
}

impl<'a, T> Access<'a, T> {
    fn new(info: &SystemInfo, field: Field, value: &'a mut T) -> Access<'a, T> {
        let slot = if info.writes.contains(&field) {
            Slot::Write(value)
        } else if info.reads.contains(&field) {
            Slot::Read(value)
        } else {
            Slot::Absent
        };
        Access::with_slot(info, field, slot)
    }

    /// A value held by the view itself, there only for a system that declares it written.
    fn kept(info: &SystemInfo, field: Field, value: T) -> Access<'a, T> {
        let slot = if info.writes.contains(&field) {
            Slot::Kept(value)
        } else {
            Slot::Absent
        };
        Access::with_slot(info, field, slot)
    }

    fn with_slot(info: &SystemInfo, field: Field, slot: Slot<'a, T>) -> Access<'a, T> {
        Access {
            system: info.name,
            field,
            slot,
            used: Cell::new(Use::default()),
        }
    }

    /// The field, for a system that declares it read or written.
    ///
    /// # Panics
    /// If the system declares neither: its declaration and its code disagree.
    #[track_caller]
    pub fn get(&self) -> &T {
        self.used.set(Use {
            read: true,
            ..self.used.get()
        });
        match &self.slot {
            Slot::Read(v) => v,
            Slot::Write(v) => v,
            Slot::Kept(v) => v,
            Slot::Absent => panic!(
                "system `{}` reads `{}`, which it does not declare (add it to its reads)",
                self.system, self.field
            ),
        }
    }

    /// The field, mutably, for a system that declares it written.
    ///
    /// # Panics
    /// If the system does not declare it among its writes.
    #[track_caller]
    pub fn get_mut(&mut self) -> &mut T {
        self.used.set(Use {
            written: true,
            ..self.used.get()
        });
        match &mut self.slot {
            Slot::Write(v) => v,
            Slot::Kept(v) => v,
            Slot::Read(_) | Slot::Absent => panic!(
                "system `{}` writes `{}`, which it does not declare (add it to its writes)",
                self.system, self.field
            ),
        }
    }

    pub fn field(&self) -> Field {
        self.field
    }

    /// Whether the system declares the field (read or written).
    pub fn is_declared(&self) -> bool {
        !matches!(self.slot, Slot::Absent)
    }

    /// How the field was used so far.
    pub fn used(&self) -> Use {
        self.used.get()
    }
}

/// A particle column, by element type.
pub enum ColumnMut<'a> {
    Vec3(&'a mut Vec<Vec3>),
    F32(&'a mut Vec<f32>),
    U32(&'a mut Vec<u32>),
    Kind(&'a mut Vec<Kind>),
}

impl<'a> ColumnMut<'a> {
    /// The column's elements as bytes, to overwrite in place.
    pub fn into_bytes(self) -> &'a mut [u8] {
        match self {
            ColumnMut::Vec3(c) => bytemuck::cast_slice_mut(c.as_mut_slice()),
            ColumnMut::F32(c) => bytemuck::cast_slice_mut(c.as_mut_slice()),
            ColumnMut::U32(c) => bytemuck::cast_slice_mut(c.as_mut_slice()),
            ColumnMut::Kind(c) => bytemuck::cast_slice_mut(c.as_mut_slice()),
        }
    }
}

/// Which of the view's fields are particle columns, from their types.
trait AsColumn {
    fn as_column(&mut self) -> Option<ColumnMut<'_>> {
        None
    }

    /// The column's elements as bytes, to send.
    fn as_bytes(&self) -> Option<&[u8]> {
        None
    }
}

/// `AsColumn` for each element type a column has, as its `ColumnMut` variant.
macro_rules! columns {
    ($($variant:ident: $ty:ty),*) => {
        $(impl AsColumn for Vec<$ty> {
            fn as_column(&mut self) -> Option<ColumnMut<'_>> {
                Some(ColumnMut::$variant(self))
            }

            fn as_bytes(&self) -> Option<&[u8]> {
                Some(bytemuck::cast_slice(self.as_slice()))
            }
        })*
    };
}

columns!(Vec3: Vec3, F32: f32, U32: u32, Kind: Kind);

impl AsColumn for f32 {}
impl AsColumn for u64 {}
impl AsColumn for RunStats {}
impl AsColumn for Vec<Exclusion> {}
impl AsColumn for GaugeLog {}

/// The view's fields, each once: its name, its type, its `Field`, and its place in the
/// state. The struct, `View::new` and `View::uses` are all generated from this list, so
/// a field cannot be in one and missing from another.
macro_rules! view {
    ($($name:ident: $ty:ty = $field:ident at $($place:ident).+;)*) => {
        /// The state as one system may see it. The clock, the constants and the cell
        /// ranges are open to every system (none writes them); every particle column and
        /// every log is an [`Access`] built from the system's declaration.
        pub struct View<'a> {
            pub params: &'a Params,
            pub grid: &'a Grid,
            pub step: u64,
            pub time: f64,
            euler_every: u32,
            /// Fluid particles the scene began with, and the fraction of them that may
            /// be excluded before the run stops.
            pub fluid_initial: usize,
            pub max_excluded_fraction: f64,
            /// The lane width the CPU pair loops run at.
            pub lanes: crate::Lanes,
            /// Particles in the store when the view was made.
            pub len: usize,
            /// How many particles stay live, for a system that drops some: it declares
            /// `Field::Live` written and sets this; the executor shortens every column
            /// to it after the run (`View::live_count`).
            pub live: Access<'a, usize>,
            $(pub $name: Access<'a, $ty>,)*
        }

        impl<'a> View<'a> {
            /// The view of `s` that `info` declares.
            pub fn new(info: &SystemInfo, s: &'a mut SimState) -> View<'a> {
                View {
                    len: s.particles.len(),
                    live: Access::kept(info, Field::Live, s.particles.len()),
                    params: &s.params,
                    grid: &s.grid,
                    step: s.step,
                    time: s.time,
                    euler_every: s.euler_every,
                    fluid_initial: s.fluid_initial,
                    max_excluded_fraction: s.max_excluded_fraction,
                    lanes: s.lanes,
                    $($name: Access::new(info, Field::$field, &mut s.$($place).+),)*
                }
            }

            /// The particle column `f`, mutably (declared written), for a system that
            /// treats every column alike (a reorder); `None` for what is not a column.
            pub fn column_mut(&mut self, f: Field) -> Option<ColumnMut<'_>> {
                match f {
                    $(Field::$field => self.$name.get_mut().as_column(),)*
                    Field::Live => None,
                }
            }

            /// The bytes of particle column `f` (declared read or written), for a
            /// system that sends columns alike (a refresh); `None` for what is not a
            /// column.
            pub fn column_bytes(&self, f: Field) -> Option<&[u8]> {
                match f {
                    $(Field::$field => self.$name.get().as_bytes(),)*
                    Field::Live => None,
                }
            }

            /// How the system used each field in this run, for an audit of its
            /// declaration.
            pub fn uses(&self) -> Vec<(Field, Use)> {
                vec![
                    (Field::Live, self.live.used()),
                    $((self.$name.field(), self.$name.used())),*
                ]
            }
        }
    };
}

view! {
    pos: Vec<Vec3> = Position at particles.pos;
    vel: Vec<Vec3> = Velocity at particles.vel;
    vel_prev: Vec<Vec3> = VelocityPrev at particles.vel_prev;
    rho: Vec<f32> = Density at particles.rho;
    rho_prev: Vec<f32> = DensityPrev at particles.rho_prev;
    press: Vec<f32> = Pressure at particles.press;
    kind: Vec<Kind> = Kind at particles.kind;
    id: Vec<u32> = Id at particles.id;
    key: Vec<u32> = CellKey at particles.key;
    acc: Vec<Vec3> = Acceleration at particles.acc;
    drho: Vec<f32> = DensityRate at particles.drho;
    visc_max: Vec<f32> = ViscMax at particles.visc_max;
    vel_move: Vec<Vec3> = MoveVelocity at particles.vel_move;
    pos_prev: Vec<Vec3> = PositionPrev at particles.pos_prev;
    ghost: Vec<Vec3> = GhostOffset at particles.ghost;
    deflection: Vec<Vec3> = Deflection at particles.deflection;
    order: Vec<u32> = Order at order;
    cell_begin: Vec<u32> = CellBegin at cell_begin;
    dt: f32 = TimeStep at dt;
    dt_next: f32 = TimeStepNext at dt_next;
    pairs: u64 = Pairs at pairs;
    stats: RunStats = Stats at stats;
    exclusions: Vec<Exclusion> = Exclusions at exclusions;
    gauges: GaugeLog = Gauges at gauges;
}

impl View<'_> {
    /// The live count a system set, if it declares `Field::Live` written and set it
    /// below the store's length: what the executor shortens every column to.
    pub fn live_count(&self) -> Option<usize> {
        match self.live.slot {
            Slot::Kept(n) if n < self.len => Some(n),
            _ => None,
        }
    }

    /// Verlet's two chains are recoupled by an Euler step every N_s steps (see
    /// `SimState::is_euler_step`).
    pub fn is_euler_step(&self) -> bool {
        self.step.is_multiple_of(self.euler_every as u64)
    }

    /// Sorted indices of the boundary particles (from the cell table, which must be
    /// declared read).
    pub fn boundary_range(&self) -> Range<usize> {
        0..self.cell_begin.get()[self.grid.ncells() as usize] as usize
    }

    /// Sorted indices of the fluid particles (from the cell table).
    pub fn fluid_range(&self) -> Range<usize> {
        let n = self.grid.ncells() as usize;
        let c = self.cell_begin.get();
        c[n] as usize..c[2 * n] as usize
    }
}
