//! What a run will write into its folder, known before its first step from the scene
//! and its particle count, against the free space of the folder's file system. A
//! shortfall is a warning that names both figures, not a refusal: the estimate is of
//! the whole run, and a user may mean to stop it early or move its snapshots away.

use std::path::Path;

use crate::scene::Scene;

/// Bytes a particle takes in a snapshot: position, velocity (12 each), density,
/// pressure, kind, id (4 each) and its vertex (two 8-byte indices), 56 in all, base64
/// encoded (4/3) in the XML `.vtp`.
const SNAPSHOT_PER_PARTICLE: u64 = 56 * 4 / 3;
/// The XML around them, and a checkpoint's header.
const HEADER: u64 = 4096;
/// Bytes a particle takes in a checkpoint: position, velocity and its previous value
/// (12 each), density and its previous value, pressure, kind, id (4 each).
const CHECKPOINT_PER_PARTICLE: u64 = 56;
/// Bytes of a gauge value in `gauges.csv` (a float's shortest text, about 8
/// characters where dry gauges read `0` and wet ones up to 10, and its comma), and of
/// a row's time.
const GAUGE_VALUE: u64 = 9;
const GAUGE_TIME: u64 = 9;

/// What a run from `from` seconds to the scene's end time writes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Writes {
    pub snapshots: u64,
    pub snapshot_bytes: u64,
    /// Checkpoints on disk at once: those kept, and the next one as it is written.
    pub checkpoints: u64,
    pub checkpoint_bytes: u64,
    pub gauge_bytes: u64,
}

impl Writes {
    pub fn total(&self) -> u64 {
        self.snapshots * self.snapshot_bytes
            + self.checkpoints * self.checkpoint_bytes
            + self.gauge_bytes
    }
}

/// The files a run of `scene` with `particles` writes from time `from`, with snapshots
/// or without.
pub fn estimate(scene: &Scene, particles: usize, from: f64, snapshots: bool) -> Writes {
    let run = &scene.run;
    let span = (run.end_time - from).max(0.0);
    let outputs = (span / run.output_interval).floor() as u64 + 1;
    let g = &scene.gauges;
    let columns =
        g.heights.len() + 2 * g.pressures.len() + scene.dimension as usize * g.forces.len();
    let rows = match columns {
        0 => 0,
        _ => (span / g.interval).ceil() as u64,
    };
    let n = particles as u64;
    Writes {
        snapshots: if snapshots { outputs } else { 0 },
        snapshot_bytes: HEADER + n * SNAPSHOT_PER_PARTICLE,
        checkpoints: run.keep_checkpoints.map_or(1, u64::from) + 1,
        checkpoint_bytes: HEADER + n * CHECKPOINT_PER_PARTICLE,
        gauge_bytes: rows * (GAUGE_TIME + columns as u64 * GAUGE_VALUE),
    }
}

/// The warning for a run that will write `writes` into `dir`, if its file system has
/// less free space than that (None where it has enough, or cannot say).
pub fn shortfall(dir: &Path, writes: &Writes) -> Option<String> {
    let free = fs4::available_space(dir).ok()?;
    let need = writes.total();
    (need > free).then(|| {
        format!(
            "this run will write about {} into {} ({} snapshots of {}, checkpoints of {}, \
             {} of gauges), and its file system has {} free: it will stop with the disk \
             full, its last checkpoint whole, unless space is made (a longer \
             run.output_interval writes fewer snapshots)",
            size(need),
            dir.display(),
            writes.snapshots,
            size(writes.snapshot_bytes),
            size(writes.checkpoint_bytes),
            size(writes.gauge_bytes),
            size(free)
        )
    })
}

/// Bytes as a person reads them.
fn size(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 => format!("{:.1} GB", b as f64 / 1e9),
        b if b >= 1 << 20 => format!("{:.1} MB", b as f64 / 1e6),
        b => format!("{:.1} kB", b as f64 / 1e3),
    }
}
