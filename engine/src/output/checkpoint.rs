//! Checkpoints: everything a run needs to go on from a step as if it had never
//! stopped. A run writes one beside each snapshot (replacing the last, atomically), so
//! an interrupted run, or one stopped by an error, restarts from its last snapshot and
//! reproduces the uninterrupted run bit for bit on the CPU.
//!
//! The particle columns go as raw little-endian bytes (they are `Pod`), because a
//! text format would have to prove every float round-trips; the rest is a JSON header.
//! Only what persists from step to step is kept: every other column (keys, rates,
//! the cell table) is rewritten by the step before it is read.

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

/// Writes the persistent state of `s`.
pub fn write_checkpoint(w: &mut dyn Write, s: &SimState, context: Context) -> std::io::Result<()> {
    let p = &s.particles;
    let header = Header {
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
        particles: p.len(),
        lanes: Some(s.lanes),
    };
    let json = serde_json::to_vec(&header).map_err(std::io::Error::other)?;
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
    pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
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
    pub fn restore(self, s: &mut SimState) {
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
    }
}
