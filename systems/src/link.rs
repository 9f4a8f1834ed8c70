//! What the comm systems of one rank share: the transport to the other ranks, the
//! decomposition, and where the particles this rank owns end in its columns for the
//! current step (`exchange` appends the halo after them; `interact`, `confine` and `migrate` tell
//! halo from owned by the sort's permutation). `rebalance` replaces the cut, between
//! steps, on every rank at once.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, RwLock, RwLockReadGuard};

use sluice_engine::comm::Comm;
use sluice_engine::decompose::Decomposition;
use sluice_engine::{Field, PARTICLE_STATE, Particles, View};

pub struct Link {
    pub comm: Arc<dyn Comm>,
    decomposition: RwLock<Decomposition>,
    /// The busiest rank's excess over the mean past which `rebalance` cuts again.
    pub rebalance: f32,
    /// Particles owned at the start of the step: columns `0..owned` before the sort.
    owned: AtomicUsize,
    /// Times the domain was cut again.
    recuts: AtomicUsize,
    /// What this step's `exchange` sent and received, for `refresh`.
    halo: Mutex<Halo>,
}

/// The halo of the current step, by index before the sort (`order` maps each sorted
/// index back to one): what `exchange` sent each neighbour, and where what each sent
/// this rank was appended.
#[derive(Clone, Debug, Default)]
pub struct Halo {
    pub sent: (Vec<usize>, Vec<usize>),
    pub from_low: std::ops::Range<usize>,
    pub from_high: std::ops::Range<usize>,
    /// The ids of what the neighbours sent, from both: what the step logs about them
    /// is their owners' to log, and `migrate` forgets it by these without a look at the
    /// columns.
    pub ids: Vec<u32>,
}

impl Link {
    pub fn new(comm: Arc<dyn Comm>, decomposition: Decomposition, rebalance: f32) -> Arc<Link> {
        Arc::new(Link {
            comm,
            decomposition: RwLock::new(decomposition),
            rebalance,
            owned: AtomicUsize::new(0),
            recuts: AtomicUsize::new(0),
            halo: Mutex::new(Halo::default()),
        })
    }

    pub fn set_halo(&self, halo: Halo) {
        *self
            .halo
            .lock()
            .expect("a rank's systems run on one thread") = halo;
    }

    /// This step's halo, as `exchange` left it.
    pub fn halo(&self) -> Halo {
        self.halo
            .lock()
            .expect("a rank's systems run on one thread")
            .clone()
    }

    /// The cut in force.
    pub fn cut(&self) -> RwLockReadGuard<'_, Decomposition> {
        self.decomposition
            .read()
            .expect("a rank's systems run on one thread")
    }

    /// Puts `d` in force (every rank does, at the same point of the same step).
    pub fn recut(&self, d: Decomposition) {
        *self
            .decomposition
            .write()
            .expect("a rank's systems run on one thread") = d;
        self.recuts.fetch_add(1, Ordering::Relaxed);
    }

    /// Times `recut` was called over the run so far.
    pub fn recuts(&self) -> usize {
        self.recuts.load(Ordering::Relaxed)
    }

    pub fn rank(&self) -> usize {
        self.comm.rank()
    }

    /// Fills `halo` with `is_halo` of each sorted particle of `order` (a range of the
    /// column): the mask `interact` and `confine` skip the halo by.
    pub fn mark_halo(&self, order: &[u32], halo: &mut Vec<bool>) {
        halo.clear();
        halo.extend(order.iter().map(|&old| self.is_halo(old)));
    }

    /// This rank's cut layers under the cut in force.
    pub fn cut_layers(&self) -> CutLayers {
        use sluice_engine::grid::REACH;
        let d = self.cut();
        let (rank, n) = (self.rank(), d.slabs.len());
        let planes = &d.slabs[rank].planes;
        CutLayers {
            axis: d.axis,
            below: match rank > 0 {
                true => planes.start + REACH + 1,
                false => 0,
            },
            above: match rank + 1 < n {
                true => planes.end.saturating_sub(REACH + 1),
                false => u32::MAX,
            },
        }
    }

    /// Particles owned at the start of the step (`is_halo`'s bound).
    pub fn owned(&self) -> usize {
        self.owned.load(Ordering::Relaxed)
    }

    pub fn set_owned(&self, n: usize) {
        self.owned.store(n, Ordering::Relaxed);
    }

    /// Whether the particle the sort moved to a position from `old` (its index before
    /// the sort, `order[i]`) is halo: appended after the owned ones.
    pub fn is_halo(&self, old: u32) -> bool {
        old as usize >= self.owned.load(Ordering::Relaxed)
    }
}

/// The cell planes along the cut axis whose particles may see the halo: those within
/// `REACH` planes of a cut with a neighbour behind it, and one plane more, for a
/// particle its owner binned a rounding across the cut. A particle outside them has no
/// halo particle in its block of cells, so its sums read nothing of the halo: that
/// half of the interaction can run while a refresh of the halo travels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutLayers {
    pub axis: usize,
    /// Planes below this are in the lower cut's layers (0: no neighbour below).
    pub below: u32,
    /// Planes from this one on are in the upper cut's layers (`u32::MAX`: none above).
    pub above: u32,
}

impl CutLayers {
    /// No plane is in the layers: what a sweep over every particle passes.
    pub const NONE: CutLayers = CutLayers {
        axis: 0,
        below: 0,
        above: u32::MAX,
    };

    /// Whether the cell `cell` (its index along each axis) is in the layers.
    pub fn holds(&self, cell: [u32; 3]) -> bool {
        let plane = cell[self.axis];
        plane < self.below || plane >= self.above
    }
}

/// Every particle column a run has: what `exchange` and `migrate` grow and shrink.
pub fn columns(ghost: bool, xsph: bool, symplectic: bool, deflection: bool) -> Vec<Field> {
    PARTICLE_STATE
        .iter()
        .copied()
        .filter(|&f| ghost || f != Field::GhostOffset)
        .chain([
            Field::CellKey,
            Field::Acceleration,
            Field::DensityRate,
            Field::ViscMax,
        ])
        .chain(xsph.then_some(Field::MoveVelocity))
        .chain(symplectic.then_some(Field::PositionPrev))
        .chain(deflection.then_some(Field::Deflection))
        .collect()
}

/// The particle columns of a view that declares them all written, as a store of their
/// own (the view's columns are left empty until `give_back`): `exchange` and `migrate`
/// add and drop particles in every column at once. Columns a run does not have stay
/// empty (`vel_move` without XSPH, `ghost` without mDBC, `pos_prev` without
/// Symplectic, `deflection` without the no-penetration correction).
pub fn lend(v: &mut View) -> Particles {
    Particles {
        pos: std::mem::take(v.pos.get_mut()),
        vel: std::mem::take(v.vel.get_mut()),
        vel_prev: std::mem::take(v.vel_prev.get_mut()),
        rho: std::mem::take(v.rho.get_mut()),
        rho_prev: std::mem::take(v.rho_prev.get_mut()),
        press: std::mem::take(v.press.get_mut()),
        kind: std::mem::take(v.kind.get_mut()),
        id: std::mem::take(v.id.get_mut()),
        key: std::mem::take(v.key.get_mut()),
        acc: std::mem::take(v.acc.get_mut()),
        drho: std::mem::take(v.drho.get_mut()),
        visc_max: std::mem::take(v.visc_max.get_mut()),
        vel_move: optional(&mut v.vel_move),
        pos_prev: optional(&mut v.pos_prev),
        ghost: optional(&mut v.ghost),
        deflection: optional(&mut v.deflection),
    }
}

/// A column the view may not declare (absent from the run).
fn optional(c: &mut sluice_engine::Access<'_, Vec<glam::Vec3>>) -> Vec<glam::Vec3> {
    match c.is_declared() {
        true => std::mem::take(c.get_mut()),
        false => Vec::new(),
    }
}

/// Puts the columns `lend` took back into the view.
pub fn give_back(v: &mut View, p: Particles) {
    *v.pos.get_mut() = p.pos;
    *v.vel.get_mut() = p.vel;
    *v.vel_prev.get_mut() = p.vel_prev;
    *v.rho.get_mut() = p.rho;
    *v.rho_prev.get_mut() = p.rho_prev;
    *v.press.get_mut() = p.press;
    *v.kind.get_mut() = p.kind;
    *v.id.get_mut() = p.id;
    *v.key.get_mut() = p.key;
    *v.acc.get_mut() = p.acc;
    *v.drho.get_mut() = p.drho;
    *v.visc_max.get_mut() = p.visc_max;
    for (column, values) in [
        (&mut v.vel_move, p.vel_move),
        (&mut v.pos_prev, p.pos_prev),
        (&mut v.ghost, p.ghost),
        (&mut v.deflection, p.deflection),
    ] {
        if column.is_declared() {
            *column.get_mut() = values;
        }
    }
}

/// How a run of `setup` over `ranks` ranks cuts the domain: `decompose::slabs` of its
/// live particles, weighed by the work its pipeline gives each kind
/// (`decompose::wall_cost`), with the halo it needs (`decompose::halo_width`). Every
/// rank computes the same cut; `sluice plan --ranks` prints it.
pub fn decomposition(
    setup: &sluice_engine::scene::Setup,
    ranks: usize,
) -> Result<sluice_engine::decompose::Decomposition, sluice_engine::decompose::DecomposeError> {
    use sluice_engine::decompose;
    use sluice_engine::scene::{BoundaryKind, Integrator};
    let s = &setup.state;
    let p = &s.particles;
    let (pos, kind): (Vec<glam::Vec3>, Vec<sluice_engine::Kind>) = p
        .pos
        .iter()
        .zip(&p.kind)
        .filter(|(_, k)| **k != sluice_engine::Kind::EXCLUDED)
        .unzip();
    let halo = decompose::halo_width(&s.params, &p.ghost);
    let sweeps = if setup.integrator == Integrator::Symplectic {
        2
    } else {
        1
    };
    let walls = decompose::wall_cost(setup.boundary_kind == BoundaryKind::Modified, sweeps);
    decompose::slabs(&s.grid, (&pos, &kind), walls, ranks, halo)
}

/// Keeps in `setup` the particles that `comm`'s rank owns under `decomposition`, and
/// returns the link that rank's comm systems share.
pub fn partition(
    setup: &mut sluice_engine::scene::Setup,
    comm: Arc<dyn Comm>,
) -> Result<Arc<Link>, sluice_engine::decompose::DecomposeError> {
    let d = decomposition(setup, comm.size())?;
    let p = &mut setup.state.particles;
    let keep: Vec<bool> = p
        .pos
        .iter()
        .map(|x| d.owner(x[d.axis]) == comm.rank())
        .collect();
    p.retain(&keep);
    Ok(Link::new(comm, d, setup.rebalance))
}

/// Appends to `p` the parcels the two neighbours sent (`Comm::swap`'s answer); what
/// cannot be read stops the step, naming the rank and `what` it was.
pub fn adopt(
    p: &mut Particles,
    (from_low, from_high): (Vec<u8>, Vec<u8>),
    step: u64,
    rank: usize,
    what: &str,
) -> Result<(), sluice_engine::StepError> {
    for bytes in [from_low, from_high] {
        let parcel = sluice_engine::parcel::from_bytes(&bytes).map_err(|e| {
            sluice_engine::StepError::Comm {
                step,
                rank,
                message: format!("{what}: {e}"),
            }
        })?;
        p.append(&parcel);
    }
    Ok(())
}

/// Sends the particles `mine[k]` for each k of `down` to rank - 1 and of `up` to
/// rank + 1, drops them and every other particle `keep` says no to, and adopts what the
/// neighbours send: `migrate`'s hand-over, and each of `rebalance`'s.
pub fn hand_over(
    link: &Link,
    p: &mut Particles,
    mut keep: Vec<bool>,
    mine: &[usize],
    (down, up): (Vec<usize>, Vec<usize>),
    (step, what): (u64, &str),
) -> Result<(), sluice_engine::StepError> {
    let mut pack = |which: Vec<usize>| -> Vec<u8> {
        let which: Vec<usize> = which.into_iter().map(|k| mine[k]).collect();
        for &i in &which {
            keep[i] = false;
        }
        sluice_engine::parcel::to_bytes(&p.take(&which))
    };
    let (down, up) = (pack(down), pack(up));
    p.retain(&keep);
    let sent = link.comm.swap(down, up);
    adopt(p, sent, step, link.rank(), what)
}
