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
use crate::pipeline::SystemInfo;
use crate::state::{Exclusion, GaugeLog, RunStats, SimState};

enum Slot<'a, T> {
    Absent,
    Read(&'a T),
    Write(&'a mut T),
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
        Access {
            system: info.name,
            field,
            slot,
            used: Cell::new(Use::default()),
        }
    }

    fn read_only(field: Field, value: &'a T) -> Access<'a, T> {
        Access {
            system: "inspect",
            field,
            slot: Slot::Read(value),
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
            Slot::Read(_) | Slot::Absent => panic!(
                "system `{}` writes `{}`, which it does not declare (add it to its writes)",
                self.system, self.field
            ),
        }
    }

    pub fn field(&self) -> Field {
        self.field
    }

    /// How the field was used so far.
    pub fn used(&self) -> Use {
        self.used.get()
    }
}

/// The state as one system may see it. The clock, the constants and the cell ranges are
/// open to every system (none writes them); every particle column and every log is an
/// [`Access`] built from the system's declaration.
pub struct View<'a> {
    pub params: &'a Params,
    pub grid: &'a Grid,
    pub step: u64,
    pub time: f64,
    euler_every: u32,
    /// Fluid particles the scene began with, and the fraction of them that may be
    /// excluded before the run stops.
    pub fluid_initial: usize,
    pub max_excluded_fraction: f64,
    /// Particles in the store when the view was made.
    pub len: usize,
    pub pos: Access<'a, Vec<Vec3>>,
    pub vel: Access<'a, Vec<Vec3>>,
    pub vel_prev: Access<'a, Vec<Vec3>>,
    pub rho: Access<'a, Vec<f32>>,
    pub rho_prev: Access<'a, Vec<f32>>,
    pub press: Access<'a, Vec<f32>>,
    pub kind: Access<'a, Vec<Kind>>,
    pub id: Access<'a, Vec<u32>>,
    pub key: Access<'a, Vec<u32>>,
    pub acc: Access<'a, Vec<Vec3>>,
    pub drho: Access<'a, Vec<f32>>,
    pub visc_max: Access<'a, Vec<f32>>,
    pub vel_move: Access<'a, Vec<Vec3>>,
    pub ghost: Access<'a, Vec<Vec3>>,
    pub order: Access<'a, Vec<u32>>,
    pub cell_begin: Access<'a, Vec<u32>>,
    pub dt: Access<'a, f32>,
    pub pairs: Access<'a, u64>,
    pub stats: Access<'a, RunStats>,
    pub exclusions: Access<'a, Vec<Exclusion>>,
    pub gauges: Access<'a, GaugeLog>,
}

/// A view of every field of `$s`, each made by `$make(args.., field, &[mut] value)`: the one
/// list of which field is which, for both constructors.
macro_rules! view {
    ($s:ident, $make:path, ($($arg:expr),*), $($m:tt)?) => {{
        let p = & $($m)? $s.particles;
        View {
            params: &$s.params,
            grid: &$s.grid,
            step: $s.step,
            time: $s.time,
            euler_every: $s.euler_every,
            fluid_initial: $s.fluid_initial,
            max_excluded_fraction: $s.max_excluded_fraction,
            len: p.pos.len(),
            pos: $make($($arg,)* Field::Position, & $($m)? p.pos),
            vel: $make($($arg,)* Field::Velocity, & $($m)? p.vel),
            vel_prev: $make($($arg,)* Field::VelocityPrev, & $($m)? p.vel_prev),
            rho: $make($($arg,)* Field::Density, & $($m)? p.rho),
            rho_prev: $make($($arg,)* Field::DensityPrev, & $($m)? p.rho_prev),
            press: $make($($arg,)* Field::Pressure, & $($m)? p.press),
            kind: $make($($arg,)* Field::Kind, & $($m)? p.kind),
            id: $make($($arg,)* Field::Id, & $($m)? p.id),
            key: $make($($arg,)* Field::CellKey, & $($m)? p.key),
            acc: $make($($arg,)* Field::Acceleration, & $($m)? p.acc),
            drho: $make($($arg,)* Field::DensityRate, & $($m)? p.drho),
            visc_max: $make($($arg,)* Field::ViscMax, & $($m)? p.visc_max),
            vel_move: $make($($arg,)* Field::MoveVelocity, & $($m)? p.vel_move),
            ghost: $make($($arg,)* Field::GhostOffset, & $($m)? p.ghost),
            order: $make($($arg,)* Field::Order, & $($m)? $s.order),
            cell_begin: $make($($arg,)* Field::CellBegin, & $($m)? $s.cell_begin),
            dt: $make($($arg,)* Field::TimeStep, & $($m)? $s.dt),
            pairs: $make($($arg,)* Field::Pairs, & $($m)? $s.pairs),
            stats: $make($($arg,)* Field::Stats, & $($m)? $s.stats),
            exclusions: $make($($arg,)* Field::Exclusions, & $($m)? $s.exclusions),
            gauges: $make($($arg,)* Field::Gauges, & $($m)? $s.gauges),
        }
    }};
}

impl<'a> View<'a> {
    /// The view of `s` that `info` declares.
    pub fn new(info: &SystemInfo, s: &'a mut SimState) -> View<'a> {
        view!(s, Access::new, (info), mut)
    }

    /// Every field of `s`, read-only: for code outside a pipeline (a test driving a GPU
    /// twin alone) that needs what a stage would see.
    pub fn of(s: &'a SimState) -> View<'a> {
        view!(s, Access::read_only, (),)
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

    /// How the system used each field in this run, for an audit of its declaration.
    pub fn uses(&self) -> Vec<(Field, Use)> {
        fn u<T>(a: &Access<'_, T>) -> (Field, Use) {
            (a.field(), a.used())
        }
        vec![
            u(&self.pos),
            u(&self.vel),
            u(&self.vel_prev),
            u(&self.rho),
            u(&self.rho_prev),
            u(&self.press),
            u(&self.kind),
            u(&self.id),
            u(&self.key),
            u(&self.acc),
            u(&self.drho),
            u(&self.visc_max),
            u(&self.vel_move),
            u(&self.ghost),
            u(&self.order),
            u(&self.cell_begin),
            u(&self.dt),
            u(&self.pairs),
            u(&self.stats),
            u(&self.exclusions),
            u(&self.gauges),
        ]
    }
}
