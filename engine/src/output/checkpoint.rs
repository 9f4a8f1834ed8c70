//! Checkpoints: everything a run needs to go on from a step as if it had never
//! stopped. A run writes one beside each snapshot (replacing the last, atomically), so
//! an interrupted run, or one stopped by an error, restarts from its last snapshot and
//! reproduces the uninterrupted run bit for bit on the CPU.
//!
//! The particle columns go as raw little-endian bytes (they are `Pod`), because a
//! text format would have to prove every float round-trips; the rest is a JSON header.
//! Only what persists from step to step is kept: every other column (keys, rates,
//! the cell table) is rewritten by the step before it is read.
//!
//! A distributed run writes one piece per rank (its own particles and exclusions) into
//! a folder of that step, then rank 0 a manifest in the same format that holds no
//! particles and names the pieces. The manifest is renamed into place only after every
//! piece is whole, so the manifest on disk always names a whole set; `Checkpoint::read`
//! of a manifest reads its pieces as one checkpoint, whatever the rank count.

use crate::lanes::Lanes;
use std::io::{Read, Write};
use std::path::Path;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::particles::Particles;
use crate::state::{Exclusion, GaugeLog, RunStats, SimState};

const MAGIC: &[u8; 8] = b"SLUICECK";
const VERSION: u32 = 1;

/// The clock, counters and logs of a checkpoint, with what the caller adds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub version: u32,
    /// The scene the run was made from, as its writer describes it (the command line
    /// compares it with the scene of a restart).
    pub scene: String,
    pub step: u64,
    pub time: f64,
    pub dt: f32,
    /// Symplectic's dt for the next step (absent from checkpoints written before it).
    #[serde(default)]
    pub dt_next: f32,
    pub stats: RunStats,
    pub exclusions: Vec<Exclusion>,
    pub gauges: GaugeLog,
    /// `Stage::next_due` of every stage, by system name, in pipeline order.
    pub next_due: Vec<(String, f64)>,
    /// Snapshots written so far.
    pub snapshots: usize,
    /// Wall seconds the run had taken to get here, over all its restarts: what a
    /// result cost is the sum.
    pub wall_s: f64,
    pub particles: usize,
    /// The lane width of the CPU pair loops that wrote it (absent before they had one:
    /// those were scalar).
    #[serde(default)]
    pub lanes: Option<Lanes>,
    /// The files of a distributed run's pieces, relative to this one's folder (empty in
    /// a piece and in a one-process checkpoint).
    #[serde(default)]
    pub pieces: Vec<String>,
}

/// What a restart takes from a checkpoint besides the state: when each stage is next
/// due, and what the run had written and cost before it.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    pub step: u64,
    pub time: f64,
    pub next_due: Vec<(String, f64)>,
    pub snapshots: usize,
    pub wall_s: f64,
    pub lanes: Option<Lanes>,
}

/// A checkpoint read back.
pub struct Checkpoint {
    pub header: Header,
    /// The persistent columns; those a step rewrites are empty until `restore`.
    pub particles: Particles,
}

/// Why a checkpoint could not be read; the caller names the file.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("not a Sluice checkpoint (no SLUICECK header)")]
    NotACheckpoint,
    #[error("checkpoint version {0}, this build reads version {VERSION}")]
    Version(u32),
    #[error("unreadable header: {0}")]
    Header(#[from] serde_json::Error),
    #[error("piece {piece}: {source}")]
    Piece {
        piece: String,
        #[source]
        source: Box<CheckpointError>,
    },
    #[error("piece {piece} is of step {theirs}, the manifest of step {ours}")]
    PieceStep {
        piece: String,
        theirs: u64,
        ours: u64,
    },
    #[error("column {column} holds {bytes} bytes, expected {expected} for {particles} particles")]
    Column {
        column: &'static str,
        bytes: u64,
        expected: u64,
        particles: usize,
    },
}

fn put(w: &mut dyn Write, bytes: &[u8]) -> std::io::Result<()> {
    w.write_all(&(bytes.len() as u64).to_le_bytes())?;
    w.write_all(bytes)
}

/// What the caller adds to the state in a checkpoint.
pub struct Context<'a> {
    /// The scene, described so that a restart can tell it is the same.
    pub scene: &'a str,
    pub next_due: Vec<(String, f64)>,
    pub snapshots: usize,
    pub wall_s: f64,
}

fn header(s: &SimState, context: Context) -> Header {
    Header {
        version: VERSION,
        scene: context.scene.to_owned(),
        next_due: context.next_due,
        snapshots: context.snapshots,
        wall_s: context.wall_s,
        step: s.step,
        time: s.time,
        dt: s.dt,
        dt_next: s.dt_next,
        stats: s.stats.clone(),
        exclusions: s.exclusions.clone(),
        gauges: s.gauges.clone(),
        particles: s.particles.len(),
        lanes: Some(s.lanes),
        pieces: Vec::new(),
    }
}

/// Writes the persistent state of `s`.
pub fn write_checkpoint(w: &mut dyn Write, s: &SimState, context: Context) -> std::io::Result<()> {
    write_parts(w, &header(s, context), &s.particles)
}

/// Writes a distributed run's manifest: the clock and logs of `s` (rank 0's state, its
/// pair count the sum over the ranks, its gauges collected over them) with `pieces`,
/// and no particles of its own.
pub fn write_manifest(
    w: &mut dyn Write,
    s: &SimState,
    context: Context,
    pairs: u64,
    pieces: Vec<String>,
) -> std::io::Result<()> {
    let mut h = header(s, context);
    h.particles = 0;
    h.exclusions.clear();
    h.stats.pairs = pairs;
    h.pieces = pieces;
    write_parts(w, &h, &Particles::default())
}

fn write_parts(w: &mut dyn Write, header: &Header, p: &Particles) -> std::io::Result<()> {
    let json = serde_json::to_vec(header).map_err(std::io::Error::other)?;
    w.write_all(MAGIC)?;
    put(w, &json)?;
    put(w, bytemuck::cast_slice(&p.pos))?;
    put(w, bytemuck::cast_slice(&p.vel))?;
    put(w, bytemuck::cast_slice(&p.vel_prev))?;
    put(w, bytemuck::cast_slice(&p.rho))?;
    put(w, bytemuck::cast_slice(&p.rho_prev))?;
    put(w, bytemuck::cast_slice(&p.press))?;
    put(w, bytemuck::cast_slice(&p.kind))?;
    put(w, bytemuck::cast_slice(&p.id))
}

fn take(r: &mut dyn Read, limit: u64) -> Result<Vec<u8>, CheckpointError> {
    let mut len = [0u8; 8];
    r.read_exact(&mut len)?;
    let len = u64::from_le_bytes(len);
    if len > limit {
        return Err(CheckpointError::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("a section of {len} bytes, more than the file holds"),
        )));
    }
    let mut bytes = vec![0u8; len as usize];
    r.read_exact(&mut bytes)?;
    Ok(bytes)
}

fn column<T: bytemuck::Pod>(
    r: &mut dyn Read,
    name: &'static str,
    n: usize,
    limit: u64,
) -> Result<Vec<T>, CheckpointError> {
    let bytes = take(r, limit)?;
    let expected = (n * std::mem::size_of::<T>()) as u64;
    if bytes.len() as u64 != expected {
        return Err(CheckpointError::Column {
            column: name,
            bytes: bytes.len() as u64,
            expected,
            particles: n,
        });
    }
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

impl Checkpoint {
    /// Reads a checkpoint; a manifest is read with all its pieces, as one.
    pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let mut whole = Checkpoint::read_one(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let pieces = std::mem::take(&mut whole.header.pieces);
        if pieces.is_empty() {
            return Ok(whole);
        }
        for piece in pieces {
            let located = |source| CheckpointError::Piece {
                piece: piece.clone(),
                source: Box::new(source),
            };
            let part = Checkpoint::read_one(&dir.join(&piece)).map_err(located)?;
            if part.header.step != whole.header.step {
                return Err(CheckpointError::PieceStep {
                    piece,
                    theirs: part.header.step,
                    ours: whole.header.step,
                });
            }
            whole.particles.append(&part.particles);
            whole.header.particles += part.header.particles;
            whole.header.exclusions.extend(part.header.exclusions);
        }
        // Each rank logs its own exclusions in step order; as one log, by step and id.
        whole.header.exclusions.sort_by_key(|e| (e.step, e.id));
        Ok(whole)
    }

    fn read_one(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let limit = std::fs::metadata(path)?.len();
        let mut r = std::io::BufReader::new(std::fs::File::open(path)?);
        let mut magic = [0u8; 8];
        if r.read_exact(&mut magic).is_err() || &magic != MAGIC {
            return Err(CheckpointError::NotACheckpoint);
        }
        let header: Header = serde_json::from_slice(&take(&mut r, limit)?)?;
        if header.version != VERSION {
            return Err(CheckpointError::Version(header.version));
        }
        let n = header.particles;
        let particles = Particles {
            pos: column(&mut r, "pos", n, limit)?,
            vel: column(&mut r, "vel", n, limit)?,
            vel_prev: column(&mut r, "vel_prev", n, limit)?,
            rho: column(&mut r, "rho", n, limit)?,
            rho_prev: column(&mut r, "rho_prev", n, limit)?,
            press: column(&mut r, "press", n, limit)?,
            kind: column(&mut r, "kind", n, limit)?,
            id: column(&mut r, "id", n, limit)?,
            ..Particles::default()
        };
        Ok(Checkpoint { header, particles })
    }

    /// Puts the checkpoint's particles, clock and logs into `s`, a state built from
    /// the same scene; the columns a step rewrites are sized to match and zeroed. The
    /// ghost offsets (mDBC) are not stored: they come from the geometry, so they are
    /// taken from `s`, fresh from the build and in id order, by each particle's id.
    pub fn restore(self, s: &mut SimState) -> Schedule {
        let n = self.header.particles;
        let xsph = !s.particles.vel_move.is_empty();
        let symplectic = !s.particles.pos_prev.is_empty();
        let built = &s.particles.ghost;
        let ghost = if built.is_empty() {
            Vec::new()
        } else {
            self.particles
                .id
                .iter()
                .map(|&i| built.get(i as usize).copied().unwrap_or_default())
                .collect()
        };
        s.particles = Particles {
            ghost,
            key: vec![0; n],
            acc: vec![Vec3::ZERO; n],
            drho: vec![0.0; n],
            visc_max: vec![0.0; n],
            vel_move: if xsph {
                vec![Vec3::ZERO; n]
            } else {
                Vec::new()
            },
            pos_prev: if symplectic {
                vec![Vec3::ZERO; n]
            } else {
                Vec::new()
            },
            ..self.particles
        };
        let h = self.header;
        s.step = h.step;
        s.time = h.time;
        s.dt = h.dt;
        s.dt_next = h.dt_next;
        s.pairs = 0;
        s.stats = h.stats;
        s.exclusions = h.exclusions;
        s.gauges = h.gauges;
        Schedule {
            step: h.step,
            time: h.time,
            next_due: h.next_due,
            snapshots: h.snapshots,
            wall_s: h.wall_s,
            lanes: h.lanes,
        }
    }
}
