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
//! The file is the magic `SLUICECK`, then sections, each a `u64` length (little-endian)
//! and its bytes: the header, then the columns of `COLUMNS` in that order. Since
//! version 2 each section is followed by the CRC-32 of its length and bytes, because a
//! restart from a flipped bit in a position or a density would go on silently from a
//! state no run was in; the reader still takes version 1, which has none. Every error
//! names the section it found wrong, and nothing is allocated beyond what the file
//! holds, whatever a damaged length field claims.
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
const VERSION: u32 = 2;

/// The columns in file order, as errors name them.
const COLUMNS: [&str; 8] = [
    "column `pos`",
    "column `vel`",
    "column `vel_prev`",
    "column `rho`",
    "column `rho_prev`",
    "column `press`",
    "column `kind`",
    "column `id`",
];

const HEADER: &str = "header";
const THE_MAGIC: &str = "the magic `SLUICECK`";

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
    #[serde(deserialize_with = "stats")]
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

/// `RunStats` as a header holds it. serde_json writes a non-finite float as `null`, and
/// `dt_min` is +inf until the first step ends, so a checkpoint written before then (the
/// one beside the first snapshot) holds `null` there: read back as the +inf it was.
fn stats<'de, D: serde::Deserializer<'de>>(d: D) -> Result<RunStats, D::Error> {
    let mut value = serde_json::Value::deserialize(d)?;
    let unset = value.get("dt_min").is_some_and(serde_json::Value::is_null);
    if unset {
        value["dt_min"] = 0.into();
    }
    let mut stats = RunStats::deserialize(value).map_err(serde::de::Error::custom)?;
    if unset {
        stats.dt_min = f32::INFINITY;
    }
    Ok(stats)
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

/// Why a checkpoint could not be read; the caller names the file. An error about the
/// content names its section (`header`, or a column such as ``column `rho` ``), so that
/// a damaged file says where it is damaged.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("not a Sluice checkpoint (it does not start with SLUICECK)")]
    NotACheckpoint,
    #[error("checkpoint version {0}, this build reads versions 1 and 2")]
    Version(u32),
    #[error("header: unreadable JSON: {0}")]
    Header(#[from] serde_json::Error),
    #[error(
        "{section}: checksum mismatch (stored {stored:#010x}, computed {computed:#010x}): \
         the file is damaged"
    )]
    Checksum {
        section: &'static str,
        stored: u32,
        computed: u32,
    },
    /// `part` says which piece of the section: its length field, its bytes (empty) or
    /// its checksum.
    #[error("the file ends in {part}{section} after {got} of {expected} bytes")]
    Truncated {
        section: &'static str,
        part: &'static str,
        got: u64,
        expected: u64,
    },
    #[error(
        "{section}: a length of {length} bytes, more than the whole file ({file} bytes): \
         the file is damaged"
    )]
    Length {
        section: &'static str,
        length: u64,
        file: u64,
    },
    #[error(
        "{column} holds {bytes} bytes, but the header counts {particles} particles, which \
         take {expected}"
    )]
    Column {
        column: &'static str,
        bytes: u64,
        expected: u128,
        particles: usize,
    },
    #[error(
        "{extra} bytes after column `id`, the last section: the file is more than one \
         checkpoint"
    )]
    Trailing { extra: u64 },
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
    #[error("piece {piece} names pieces of its own: it is a manifest, not a piece")]
    Nested { piece: String },
    #[error("particle {id} is in piece {first} and in piece {second}: a piece is there twice")]
    Duplicate {
        id: u32,
        first: String,
        second: String,
    },
}

/// Writes one section: its length, its bytes and its checksum; `chain` is the checksum
/// of the section before (0 before the header), and becomes this one's.
fn put(w: &mut dyn Write, chain: &mut u32, bytes: &[u8]) -> std::io::Result<()> {
    let length = (bytes.len() as u64).to_le_bytes();
    w.write_all(&length)?;
    w.write_all(bytes)?;
    *chain = checksum(*chain, &length, bytes);
    w.write_all(&chain.to_le_bytes())
}

/// The CRC-32 of a section's length and bytes, continued from the checksum of the
/// section before: so each checksum covers the file from the header on, and a section
/// moved, or spliced in from another checkpoint, is caught like a damaged one.
fn checksum(chain: u32, length: &[u8; 8], bytes: &[u8]) -> u32 {
    let mut h = crc32fast::Hasher::new_with_initial(chain);
    h.update(length);
    h.update(bytes);
    h.finalize()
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
    let chain = &mut 0;
    put(w, chain, &json)?;
    put(w, chain, bytemuck::cast_slice(&p.pos))?;
    put(w, chain, bytemuck::cast_slice(&p.vel))?;
    put(w, chain, bytemuck::cast_slice(&p.vel_prev))?;
    put(w, chain, bytemuck::cast_slice(&p.rho))?;
    put(w, chain, bytemuck::cast_slice(&p.rho_prev))?;
    put(w, chain, bytemuck::cast_slice(&p.press))?;
    put(w, chain, bytemuck::cast_slice(&p.kind))?;
    put(w, chain, bytemuck::cast_slice(&p.id))
}

/// The version alone, read before the rest of the header: a file of another version may
/// have other fields, and should be refused for its version, not for a missing field.
#[derive(Deserialize)]
#[serde(rename = "Header")]
struct Stamp {
    version: u32,
}

/// A reader that knows how far it is into a file of known size, so that a truncated
/// file says how far it got and a length field is checked against what is left before
/// anything is allocated for it.
struct Source<R> {
    r: R,
    at: u64,
    size: u64,
    /// Bytes read ahead and given back (the four after a version 1 header, read as if
    /// they were its checksum).
    back: Vec<u8>,
    /// The checksum of the last section verified.
    chain: u32,
}

impl<R: Read> Source<R> {
    /// Fills `buf` unless the file ends first; the bytes it got.
    fn fill(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let mut n = self.back.len().min(buf.len());
        buf[..n].copy_from_slice(&self.back[..n]);
        self.back.drain(..n);
        while n < buf.len() {
            match self.r.read(&mut buf[n..]) {
                Ok(0) => break,
                Ok(k) => n += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        self.at += n as u64;
        Ok(n)
    }

    fn exact(
        &mut self,
        buf: &mut [u8],
        section: &'static str,
        part: &'static str,
    ) -> Result<(), CheckpointError> {
        let got = self.fill(buf)?;
        if got < buf.len() {
            return Err(CheckpointError::Truncated {
                section,
                part,
                got: got as u64,
                expected: buf.len() as u64,
            });
        }
        Ok(())
    }

    fn unread(&mut self, bytes: &[u8]) {
        self.back.splice(0..0, bytes.iter().copied());
        self.at -= bytes.len() as u64;
    }

    /// One section's bytes, and the checksum they should have.
    fn section(&mut self, section: &'static str) -> Result<(Vec<u8>, u32), CheckpointError> {
        let mut length = [0u8; 8];
        self.exact(&mut length, section, "the length of ")?;
        let n = u64::from_le_bytes(length);
        let file = self.size;
        let too_long = CheckpointError::Length {
            section,
            length: n,
            file,
        };
        if n > file {
            return Err(too_long);
        }
        let left = file.saturating_sub(self.at);
        if n > left {
            return Err(CheckpointError::Truncated {
                section,
                part: "",
                got: left,
                expected: n,
            });
        }
        let mut bytes = vec![0u8; usize::try_from(n).map_err(|_| too_long)?];
        self.exact(&mut bytes, section, "")?;
        let computed = checksum(self.chain, &length, &bytes);
        Ok((bytes, computed))
    }

    fn verify(&mut self, section: &'static str, computed: u32) -> Result<(), CheckpointError> {
        let mut stored = [0u8; 4];
        self.exact(&mut stored, section, "the checksum of ")?;
        let stored = u32::from_le_bytes(stored);
        if stored != computed {
            return Err(CheckpointError::Checksum {
                section,
                stored,
                computed,
            });
        }
        self.chain = computed;
        Ok(())
    }

    /// A column of `n` values, its checksum verified when the file has them.
    fn column<T: bytemuck::Pod>(
        &mut self,
        index: usize,
        n: usize,
        sealed: bool,
    ) -> Result<Vec<T>, CheckpointError> {
        let name = COLUMNS[index];
        let (bytes, computed) = self.section(name)?;
        if sealed {
            self.verify(name, computed)?;
        }
        // In u128: a damaged header may count up to 2^64 particles.
        let expected = n as u128 * size_of::<T>() as u128;
        if bytes.len() as u128 != expected {
            return Err(CheckpointError::Column {
                column: name,
                bytes: bytes.len() as u64,
                expected,
                particles: n,
            });
        }
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}

/// Reads one checkpoint file (a piece, a manifest or a whole checkpoint) of `size`
/// bytes from `r`.
fn parse(r: impl Read, size: u64) -> Result<Checkpoint, CheckpointError> {
    let mut src = Source {
        r,
        at: 0,
        size,
        back: Vec::new(),
        chain: 0,
    };
    let mut magic = [0u8; 8];
    let got = src.fill(&mut magic)?;
    if magic[..got] != MAGIC[..got] {
        return Err(CheckpointError::NotACheckpoint);
    }
    if got < MAGIC.len() {
        return Err(CheckpointError::Truncated {
            section: THE_MAGIC,
            part: "",
            got: got as u64,
            expected: MAGIC.len() as u64,
        });
    }
    let (json, computed) = src.section(HEADER)?;
    // The version is in the header, so whether a checksum follows it is known only
    // from the four bytes after it: they are its checksum in version 2, the start of
    // the next length in version 1. The checksum is trusted before the version it
    // covers; a version 1 file whose next bytes happen to match is still read as one.
    let mut tail = [0u8; 4];
    let got = src.fill(&mut tail)?;
    let sealed = got == tail.len() && u32::from_le_bytes(tail) == computed;
    let version = serde_json::from_slice::<Stamp>(&json)?.version;
    match version {
        1 => src.unread(&tail[..got]),
        2 if sealed => src.chain = computed,
        2 if got < tail.len() => {
            return Err(CheckpointError::Truncated {
                section: HEADER,
                part: "the checksum of ",
                got: got as u64,
                expected: tail.len() as u64,
            });
        }
        2 => {
            return Err(CheckpointError::Checksum {
                section: HEADER,
                stored: u32::from_le_bytes(tail),
                computed,
            });
        }
        other => return Err(CheckpointError::Version(other)),
    }
    let sealed = version >= 2;
    let header: Header = serde_json::from_slice(&json)?;
    let n = header.particles;
    let particles = Particles {
        pos: src.column(0, n, sealed)?,
        vel: src.column(1, n, sealed)?,
        vel_prev: src.column(2, n, sealed)?,
        rho: src.column(3, n, sealed)?,
        rho_prev: src.column(4, n, sealed)?,
        press: src.column(5, n, sealed)?,
        kind: src.column(6, n, sealed)?,
        id: src.column(7, n, sealed)?,
        ..Particles::default()
    };
    let end = src.at;
    if src.fill(&mut [0u8; 1])? > 0 {
        return Err(CheckpointError::Trailing {
            extra: size.saturating_sub(end).max(1),
        });
    }
    Ok(Checkpoint { header, particles })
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
        // Which piece each particle came from, to find one that is there twice (a
        // piece file copied over another of the same step).
        let mut owners: Vec<(u32, usize)> = Vec::new();
        for (index, piece) in pieces.iter().enumerate() {
            let located = |source| CheckpointError::Piece {
                piece: piece.clone(),
                source: Box::new(source),
            };
            let part = Checkpoint::read_one(&dir.join(piece)).map_err(located)?;
            if part.header.step != whole.header.step {
                return Err(CheckpointError::PieceStep {
                    piece: piece.clone(),
                    theirs: part.header.step,
                    ours: whole.header.step,
                });
            }
            if !part.header.pieces.is_empty() {
                return Err(CheckpointError::Nested {
                    piece: piece.clone(),
                });
            }
            owners.extend(part.particles.id.iter().map(|&id| (id, index)));
            whole.particles.append(&part.particles);
            whole.header.particles += part.header.particles;
            whole.header.exclusions.extend(part.header.exclusions);
        }
        owners.sort_unstable();
        if let Some(w) = owners
            .windows(2)
            .find(|w| w[0].0 == w[1].0 && w[0].1 != w[1].1)
        {
            return Err(CheckpointError::Duplicate {
                id: w[0].0,
                first: pieces[w[0].1].clone(),
                second: pieces[w[1].1].clone(),
            });
        }
        // Each rank logs its own exclusions in step order; as one log, by step and id.
        whole.header.exclusions.sort_by_key(|e| (e.step, e.id));
        Ok(whole)
    }

    fn read_one(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let size = std::fs::metadata(path)?.len();
        parse(std::io::BufReader::new(std::fs::File::open(path)?), size)
    }

    /// Puts the checkpoint's particles, clock and logs into `s`, a state built from
    /// the same scene; the columns a step rewrites are sized to match and zeroed. The
    /// ghost offsets (mDBC) are not stored: they come from the geometry, so they are
    /// taken from `s`, fresh from the build and in id order, by each particle's id.
    pub fn restore(self, s: &mut SimState) -> Schedule {
        let n = self.header.particles;
        let xsph = !s.particles.vel_move.is_empty();
        let symplectic = !s.particles.pos_prev.is_empty();
        let deflection = !s.particles.deflection.is_empty();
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
            deflection: if deflection {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::ExclusionReason;
    use std::path::Path;

    const SCENE: &str = "Scene(
        name: \"checkpoint\",
        dimension: 2,
        domain: (min: [-0.05, -0.05], max: [0.5, 0.4]),
        resolution: Dp(0.04),
        bodies: [
            Tank(min: [0.0, 0.0], max: [0.4, 0.3]),
            Fluid(min: [0.0, 0.0], max: [0.2, 0.2]),
        ],
        run: (end_time: 0.1, output_interval: 0.01),
    )";

    /// A small state with something in every part of the header.
    fn state() -> SimState {
        let path = Path::new("checkpoint.ron");
        let scene = crate::scene::parse(path, SCENE).unwrap();
        let mut s = crate::scene::build(&scene, path).unwrap().state;
        assert!(s.particles.len() > 20, "{} particles", s.particles.len());
        s.step = 41;
        s.time = 0.0123;
        s.dt = 1.5e-4;
        s.exclusions.push(Exclusion {
            id: 3,
            step: 40,
            time: 0.012,
            reason: ExclusionReason::Density(2000.0),
        });
        s.particles.rho[2] = 1003.25;
        s
    }

    fn context() -> Context<'static> {
        Context {
            scene: "unit test scene",
            next_due: vec![("interact".into(), 0.0), ("snapshot".into(), 0.02)],
            snapshots: 2,
            wall_s: 1.25,
        }
    }

    fn v2(s: &SimState) -> Vec<u8> {
        let mut bytes = Vec::new();
        write_checkpoint(&mut bytes, s, context()).unwrap();
        bytes
    }

    fn read(bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
        parse(bytes, bytes.len() as u64)
    }

    /// Where each section's bytes lie in a version 2 file: (name, start, end), the
    /// length field before them and the checksum after.
    fn sections(bytes: &[u8]) -> Vec<(&'static str, usize, usize)> {
        let mut at = MAGIC.len();
        let mut out = Vec::new();
        for name in std::iter::once(HEADER).chain(COLUMNS) {
            let n = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
            out.push((name, at + 8, at + 8 + n));
            at += 8 + n + 4;
        }
        assert_eq!(at, bytes.len());
        out
    }

    #[test]
    fn crc32_of_the_check_string() {
        assert_eq!(crc32fast::hash(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn a_version_2_file_round_trips() {
        let s = state();
        let bytes = v2(&s);
        let c = read(&bytes).unwrap();
        assert_eq!(c.header, header(&s, context()));
        assert_eq!(c.header.version, 2);
        // Before the first step ends it is +inf, which JSON spells `null`.
        assert_eq!(c.header.stats.dt_min, f32::INFINITY);
        let p = &s.particles;
        assert_eq!(c.particles.pos, p.pos);
        assert_eq!(c.particles.vel, p.vel);
        assert_eq!(c.particles.vel_prev, p.vel_prev);
        assert_eq!(c.particles.rho, p.rho);
        assert_eq!(c.particles.rho_prev, p.rho_prev);
        assert_eq!(c.particles.press, p.press);
        assert_eq!(c.particles.kind, p.kind);
        assert_eq!(c.particles.id, p.id);
    }

    #[test]
    fn a_version_1_file_still_loads() {
        let s = state();
        let mut h = header(&s, context());
        h.version = 1;
        // The old layout, written out by hand: sections without checksums.
        let mut bytes = MAGIC.to_vec();
        let mut section = |b: &[u8]| {
            bytes.extend_from_slice(&(b.len() as u64).to_le_bytes());
            bytes.extend_from_slice(b);
        };
        let p = &s.particles;
        section(&serde_json::to_vec(&h).unwrap());
        section(bytemuck::cast_slice(&p.pos));
        section(bytemuck::cast_slice(&p.vel));
        section(bytemuck::cast_slice(&p.vel_prev));
        section(bytemuck::cast_slice(&p.rho));
        section(bytemuck::cast_slice(&p.rho_prev));
        section(bytemuck::cast_slice(&p.press));
        section(bytemuck::cast_slice(&p.kind));
        section(bytemuck::cast_slice(&p.id));
        let c = read(&bytes).unwrap();
        assert_eq!(c.header, h);
        assert_eq!(c.particles.pos, p.pos);
        assert_eq!(c.particles.id, p.id);
        let mut v2 = v2(&s);
        v2.truncate(v2.len() - 1);
        assert!(read(&v2).is_err());
        // What the old writer never wrote is refused there too.
        bytes.push(0);
        let e = read(&bytes).err().unwrap().to_string();
        assert_eq!(
            e,
            "1 bytes after column `id`, the last section: the file is more than one checkpoint"
        );
    }

    #[test]
    fn one_flipped_byte_in_each_section_is_caught_and_named() {
        let bytes = v2(&state());
        for (name, start, end) in sections(&bytes) {
            // Inside the bytes (for the header, inside the scene's string, so that it
            // is still JSON and only the checksum can tell), in the length field, and
            // in the checksum.
            let inside = if name == HEADER {
                let json = &bytes[start..end];
                start + json.windows(4).position(|w| w == b"unit").unwrap()
            } else {
                (start + end) / 2
            };
            for at in [inside, start - 8, end + 2] {
                let mut damaged = bytes.clone();
                damaged[at] ^= 0x01;
                let e = read(&damaged)
                    .err()
                    .unwrap_or_else(|| panic!("{name} at {at} loads"));
                let text = e.to_string();
                assert!(text.contains(name), "{name}, byte {at}: {text}");
                if at != start - 8 {
                    assert!(
                        matches!(e, CheckpointError::Checksum { section, .. } if section == name),
                        "{name}, byte {at}: {text}"
                    );
                    assert!(text.contains("checksum mismatch (stored 0x"), "{text}");
                    assert!(text.ends_with("the file is damaged"), "{text}");
                }
            }
        }
    }

    #[test]
    fn a_section_moved_or_spliced_in_is_caught() {
        let s = state();
        let bytes = v2(&s);
        let (_, start, _) = sections(&bytes)[4];
        let (_, other, end) = sections(&bytes)[5];
        let mut swapped = bytes[..start - 8].to_vec();
        swapped.extend_from_slice(&bytes[other - 8..end + 4]);
        swapped.extend_from_slice(&bytes[start - 8..other - 8]);
        swapped.extend_from_slice(&bytes[end + 4..]);
        let e = read(&swapped).err().unwrap().to_string();
        assert!(e.starts_with("column `rho`: checksum mismatch"), "{e}");
        // The same column, whole with its checksum, from a checkpoint of another step.
        let mut later = s.clone();
        later.step += 1;
        later.particles.vel[0].x += 1.0;
        let theirs = v2(&later);
        let (_, start, end) = sections(&bytes)[2];
        let mut spliced = bytes[..start - 8].to_vec();
        spliced.extend_from_slice(&theirs[start - 8..end + 4]);
        spliced.extend_from_slice(&bytes[end + 4..]);
        let e = read(&spliced).err().unwrap().to_string();
        assert!(e.starts_with("column `vel`: checksum mismatch"), "{e}");
    }

    #[test]
    fn every_error_says_where_and_what() {
        let bytes = v2(&state());
        let text = |b: &[u8]| read(b).err().unwrap().to_string();
        let s = sections(&bytes);
        let (_, vel_start, vel_end) = s[2];
        let cut = vel_start + 10;
        assert_eq!(
            text(&bytes[..cut]),
            format!(
                "the file ends in column `vel` after 10 of {} bytes",
                vel_end - vel_start
            )
        );
        assert_eq!(
            text(&bytes[..vel_start - 3]),
            "the file ends in the length of column `vel` after 5 of 8 bytes"
        );
        assert_eq!(
            text(&bytes[..vel_end + 1]),
            "the file ends in the checksum of column `vel` after 1 of 4 bytes"
        );
        assert_eq!(
            text(&bytes[..5]),
            "the file ends in the magic `SLUICECK` after 5 of 8 bytes"
        );
        assert!(text(b"").contains("after 0 of 8 bytes"));
        assert!(text(b"PK\x03\x04 a zip").contains("not a Sluice checkpoint"));
        let mut huge = bytes.clone();
        huge[vel_start - 8..vel_start].copy_from_slice(&u64::MAX.to_le_bytes());
        assert_eq!(
            text(&huge),
            format!(
                "column `vel`: a length of {} bytes, more than the whole file ({} bytes): \
                 the file is damaged",
                u64::MAX,
                bytes.len()
            )
        );
        let mut longer = bytes.clone();
        longer.extend_from_slice(b"junk");
        assert!(text(&longer).starts_with("4 bytes after column `id`"));
    }

    /// The sections of a version 2 file.
    fn split(bytes: &[u8]) -> Vec<Vec<u8>> {
        sections(bytes)
            .into_iter()
            .map(|(_, start, end)| bytes[start..end].to_vec())
            .collect()
    }

    /// A version 2 file of these sections.
    fn seal(sections: &[Vec<u8>]) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        let chain = &mut 0;
        for s in sections {
            put(&mut out, chain, s).unwrap();
        }
        out
    }

    /// A version 2 file with its header replaced (and sealed again).
    fn with_header(bytes: &[u8], edit: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
        let mut s = split(bytes);
        let mut h: serde_json::Value = serde_json::from_slice(&s[0]).unwrap();
        edit(&mut h);
        s[0] = serde_json::to_vec(&h).unwrap();
        seal(&s)
    }

    #[test]
    fn headers_of_other_versions_and_counts_are_refused() {
        let bytes = v2(&state());
        let text = |b: &[u8]| read(b).err().unwrap().to_string();
        let v3 = with_header(&bytes, |h| h["version"] = 3.into());
        assert_eq!(
            text(&v3),
            "checkpoint version 3, this build reads versions 1 and 2"
        );
        // A version 1 header on version 2 columns: read as version 1, the first
        // checksum runs into the next length.
        let v1 = with_header(&bytes, |h| h["version"] = 1.into());
        assert!(read(&v1).is_err());
        let count = with_header(&bytes, |h| h["particles"] = 7.into());
        assert!(
            text(&count).starts_with("column `pos` holds "),
            "{}",
            text(&count)
        );
        let huge = with_header(&bytes, |h| h["particles"] = u64::MAX.into());
        assert!(
            text(&huge).contains(&format!("the header counts {} particles", u64::MAX)),
            "{}",
            text(&huge)
        );
        let no_step = with_header(&bytes, |h| {
            h.as_object_mut().unwrap().remove("step");
        });
        assert!(
            text(&no_step).contains("missing field `step`"),
            "{}",
            text(&no_step)
        );
        let mut not_json = split(&bytes);
        not_json[0] = b"{\"version\": 2,\n  oops}".to_vec();
        let e = text(&seal(&not_json));
        assert!(
            e.starts_with("header: unreadable JSON: ") && e.contains("line 2 column 3"),
            "{e}"
        );
    }

    #[test]
    fn a_manifest_reads_its_pieces_and_refuses_a_wrong_set() {
        let s = state();
        let n = s.particles.len();
        let dir = tempfile::tempdir().unwrap();
        let piece = |name: &str, which: std::ops::Range<usize>, step: u64| {
            let mut part = s.clone();
            part.particles = s.particles.take(&which.collect::<Vec<_>>());
            part.step = step;
            let mut f = std::fs::File::create(dir.path().join(name)).unwrap();
            write_checkpoint(&mut f, &part, context()).unwrap();
        };
        piece("a.bin", 0..n / 2, s.step);
        piece("b.bin", n / 2..n, s.step);
        piece("old.bin", n / 2..n, s.step - 1);
        let manifest = |pieces: &[&str]| {
            let path = dir.path().join("checkpoint.bin");
            let mut f = std::fs::File::create(&path).unwrap();
            let pieces = pieces.iter().map(|p| p.to_string()).collect();
            write_manifest(&mut f, &s, context(), 7, pieces).unwrap();
            path
        };
        let c = Checkpoint::read(&manifest(&["a.bin", "b.bin"])).unwrap();
        assert_eq!(c.particles.id, s.particles.id);
        assert_eq!(c.header.particles, n);
        let text = |pieces: &[&str]| {
            Checkpoint::read(&manifest(pieces))
                .err()
                .unwrap()
                .to_string()
        };
        assert!(text(&["a.bin", "gone.bin"]).starts_with("piece gone.bin: "));
        assert_eq!(
            text(&["a.bin", "old.bin"]),
            "piece old.bin is of step 40, the manifest of step 41"
        );
        assert!(text(&["a.bin", "b.bin", "b.bin"]).contains("a piece is there twice"));
        assert!(text(&["a.bin", "checkpoint.bin"]).contains("it is a manifest, not a piece"));
    }
}
