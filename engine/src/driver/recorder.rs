//! The files a run writes into its folder on one clock (the scene's output interval):
//! a snapshot with its entry in `snapshots.pvd`, `gauges.csv`, the checkpoint a
//! restart goes on from, and a line of `run.log`, in that order, so the collection and
//! the log name only files already whole.
//!
//! On the ranks of a distributed run each writes its piece of the snapshot and of the
//! checkpoint; rank 0 writes what names them (`.pvtp`, the collection, the manifest)
//! and the files of the whole run (`gauges.csv`, `run.log`). After each write the ranks
//! agree whether every one succeeded (`together`), so what names the pieces is written
//! only once they are all whole, and a rank whose write failed stops every rank.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use super::clock::Clock;
use super::error::RunError;
use super::observer::Observer;
use super::restart;
use super::run_log::RunLog;
use crate::comm::Comm;
use crate::error::StepError;
use crate::output::{
    CollectionEntry, append_collection, append_gauges, cut_back, read_collection, write_collection,
    write_parallel_snapshot, write_snapshot,
};
use crate::particles::Kind;
use crate::simulation::Simulation;
use crate::state::SimState;

/// The collection of the snapshots, with their times, in the run's folder.
pub const COLLECTION: &str = "snapshots.pvd";

/// The gauges' series, in the run's folder.
pub const GAUGES: &str = "gauges.csv";

/// A snapshot as written, for a reader that checks it later.
#[derive(Clone, Debug)]
pub struct SnapshotFile {
    pub path: PathBuf,
    pub time: f64,
    /// Live particles written (excluded ones are left out).
    pub particles: usize,
    /// Sum of the ids written: checks the content, not only the header.
    pub id_sum: u64,
}

/// What goes with each snapshot so that a run can be restarted from it.
struct Checkpoints {
    fingerprint: String,
    /// Wall seconds of the run before this process (its earlier restarts).
    wall_before: f64,
    began: Instant,
    /// The step of the last checkpoint written.
    last: Option<u64>,
    /// `run.checkpoint_every_wall`, and when the last checkpoint was written.
    every_wall: Option<(f64, Instant)>,
    /// `run.keep_checkpoints`: how many of the newest stay.
    keep: usize,
}

pub struct Recorder {
    dir: PathBuf,
    clock: Clock,
    snapshots: bool,
    /// Snapshots of the run so far, over its restarts: the next one's number.
    count: usize,
    /// The snapshots this process wrote, where its caller asked (`noting_snapshots`):
    /// a long run would keep a record per output.
    written: Option<Vec<SnapshotFile>>,
    /// Where the closing tags of `snapshots.pvd` begin (None before it is written).
    collection: Option<u64>,
    /// Its entries as a restart found them, written whole with the next snapshot.
    resumed_collection: Vec<CollectionEntry>,
    /// Rows of gauges.csv at its last write, and the time of the last.
    gauge_rows: Option<(usize, f64)>,
    checkpoints: Option<Checkpoints>,
    log: Option<RunLog>,
    /// Whether the state at the start is already on disk (a restart's).
    resumed: bool,
    /// The other ranks, where this process holds one part of the run.
    world: Option<Arc<dyn Comm>>,
}

impl Recorder {
    /// Snapshots and `gauges.csv` into `dir` every `interval` simulated seconds, from
    /// the first step; no checkpoint and no log.
    pub fn files(dir: &Path, interval: f64) -> Recorder {
        Recorder {
            dir: dir.to_owned(),
            clock: Clock::new(interval),
            snapshots: true,
            count: 0,
            written: None,
            collection: None,
            resumed_collection: Vec::new(),
            gauge_rows: None,
            checkpoints: None,
            log: None,
            resumed: false,
            world: None,
        }
    }

    /// As one rank of `world`: this rank's pieces, and on rank 0 what names them and
    /// the run's own files. Before `with_restarts` and `with_log`.
    pub fn on_ranks(mut self, world: Arc<dyn Comm>) -> Recorder {
        self.world = Some(world);
        self
    }

    /// Whether this process writes the files of the whole run.
    fn lead(&self) -> bool {
        self.world.as_ref().is_none_or(|w| w.rank() == 0)
    }

    /// Keeping a record of every snapshot this process writes (`written`), for a caller
    /// that reads them back.
    pub fn noting_snapshots(mut self) -> Recorder {
        self.written = Some(Vec::new());
        self
    }

    /// Without snapshot files (gauges, checkpoints and the log only).
    pub fn without_snapshots(mut self) -> Recorder {
        self.snapshots = false;
        self
    }

    /// With a checkpoint beside each output and the run log; `fingerprint` is the
    /// scene as `restart::fingerprint` describes it, `began` when the run's clock
    /// started.
    pub fn with_restarts(mut self, fingerprint: String, began: Instant) -> Recorder {
        self.checkpoints = Some(Checkpoints {
            fingerprint,
            wall_before: 0.0,
            began,
            last: None,
            every_wall: None,
            keep: 1,
        });
        self.with_log()
    }

    /// A checkpoint also every `seconds` of wall time (between outputs).
    pub fn checkpoint_every_wall(mut self, seconds: Option<f64>) -> Recorder {
        if let Some(c) = &mut self.checkpoints {
            c.every_wall = seconds.map(|s| (s, Instant::now()));
        }
        self
    }

    /// Keeps the `keep` newest checkpoints (the last alone if None).
    pub fn keep_checkpoints(mut self, keep: Option<u32>) -> Recorder {
        if let Some(c) = &mut self.checkpoints {
            c.keep = keep.map_or(1, |k| k.max(1) as usize);
        }
        self
    }

    /// Whether a checkpoint is due on the wall clock: rank 0's clock decides for all.
    fn wall_due(&self) -> bool {
        let Some((every, last)) = self.checkpoints.as_ref().and_then(|c| c.every_wall) else {
            return false;
        };
        let mine = self.lead() && last.elapsed().as_secs_f64() >= every;
        self.sum(mine as u64) > 0
    }

    /// With the run log and no checkpoints.
    pub fn with_log(mut self) -> Recorder {
        self.log = self.lead().then(|| RunLog::new(&self.dir));
        self
    }

    /// Goes on from a checkpoint: its snapshot count, its wall time, the log in the
    /// folder, and `gauges.csv` cut back to the rows of `state` (the checkpoint's); the
    /// state at the start is not written again.
    pub fn resumed(
        &mut self,
        snapshots: usize,
        wall_before: f64,
        state: &SimState,
    ) -> Result<(), RunError> {
        let path = self.dir.join(GAUGES);
        if self.lead() {
            cut_back(&path, &state.gauges).map_err(RunError::io(&path))?;
            // Going on from a kept checkpoint replaces the run after it.
            restart::forget_later(&self.dir, Some(state.step))?;
        }
        self.count = snapshots;
        let mut entries = read_collection(&self.dir.join(COLLECTION)).unwrap_or_default();
        entries.truncate(snapshots);
        self.resumed_collection = entries;
        self.resumed = true;
        if let Some(c) = &mut self.checkpoints {
            c.wall_before = wall_before;
        }
        if let Some(log) = &mut self.log {
            log.reopen();
        }
        Ok(())
    }

    /// Adds a line to the run log (written with the next output or `flush`).
    pub fn log(&mut self, line: String) {
        if let Some(log) = &mut self.log {
            log.push(line);
        }
    }

    pub fn flush(&mut self) -> Result<(), RunError> {
        self.log.as_mut().map_or(Ok(()), RunLog::flush)
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Snapshots of the whole run, its restarts included.
    pub fn snapshot_count(&self) -> usize {
        self.count
    }

    /// The snapshots this process wrote (none unless `noting_snapshots`).
    pub fn written(&self) -> &[SnapshotFile] {
        self.written.as_deref().unwrap_or_default()
    }

    /// Rows and last time of `gauges.csv` as last written, if it was.
    pub fn gauge_rows(&self) -> Option<(usize, f64)> {
        self.gauge_rows
    }

    /// Wall seconds of the run so far, over its restarts.
    pub fn wall_s(&self) -> Option<f64> {
        self.checkpoints
            .as_ref()
            .map(|c| c.wall_before + c.began.elapsed().as_secs_f64())
    }

    /// Writes this output time's files; `snapshot` false writes all but the snapshot
    /// (the end state, kept only for a restart).
    fn write(&mut self, sim: &mut Simulation, snapshot: bool) -> Result<(), RunError> {
        let _span = tracing::info_span!("write", category = "output").entered();
        synced(sim)?;
        let name = match self.snapshots && snapshot {
            true => self.snapshot(sim)?,
            false => "no snapshot".to_owned(),
        };
        self.gauges(sim)?;
        self.checkpoint(sim)?;
        let s = &sim.state;
        let line = format!(
            "t = {:.6} s, step {}, dt = {:.3e} s, {name}, {} particles, {} excluded",
            s.time,
            s.step,
            s.dt,
            self.sum(s.particles.len() as u64),
            self.sum(s.exclusions.len() as u64)
        );
        self.log(line);
        let flushed = self.flush();
        self.together(flushed)
    }

    /// The snapshot (on a rank: its piece, and on rank 0 the `.pvtp` of all of them)
    /// and its entry in the collection; its name.
    fn snapshot(&mut self, sim: &Simulation) -> Result<String, RunError> {
        let s = &sim.state;
        let p = &s.particles;
        let live = (0..p.len()).filter(|&i| p.kind[i] != Kind::EXCLUDED);
        let particles = self.sum(live.clone().count() as u64) as usize;
        let id_sum = self.sum(live.map(|i| p.id[i] as u64).sum());
        let stem = format!("snap_{:05}", self.count);
        let name = match &self.world {
            None => {
                let name = format!("{stem}.vtp");
                let path = self.dir.join(&name);
                write_snapshot(&path, p, s.time).map_err(RunError::io(&path))?;
                name
            }
            Some(world) => {
                let (rank, ranks) = (world.rank(), world.size());
                let folder = self.dir.join(&stem);
                let path = folder.join(format!("{rank:04}.vtp"));
                let wrote = std::fs::create_dir_all(&folder)
                    .map_err(RunError::io(&folder))
                    .and_then(|()| write_snapshot(&path, p, s.time).map_err(RunError::io(&path)));
                self.together(wrote)?;
                let name = format!("{stem}.pvtp");
                let path = self.dir.join(&name);
                let pieces: Vec<String> =
                    (0..ranks).map(|r| format!("{stem}/{r:04}.vtp")).collect();
                self.lead_writes(|| {
                    write_parallel_snapshot(&path, &pieces).map_err(RunError::io(&path))
                })?;
                name
            }
        };
        let path = self.dir.join(&name);
        let entry = CollectionEntry {
            time: s.time,
            file: name.clone(),
        };
        let pvd = self.dir.join(COLLECTION);
        let mut tail = self.collection;
        let mut entries = match tail {
            Some(_) => Vec::new(),
            None => std::mem::take(&mut self.resumed_collection),
        };
        self.lead_writes(|| {
            let written = match tail {
                Some(at) => append_collection(&pvd, at, &entry),
                None => {
                    entries.push(entry);
                    write_collection(&pvd, &entries)
                }
            };
            tail = Some(written.map_err(RunError::io(&pvd))?);
            Ok(())
        })?;
        self.collection = tail;
        if let Some(written) = &mut self.written {
            written.push(SnapshotFile {
                path,
                time: s.time,
                particles,
                id_sum,
            });
        }
        self.count += 1;
        Ok(name)
    }

    /// Moves the gauge rows taken since the last output to `gauges.csv` (rank 0
    /// writes them; every rank lets them go).
    fn gauges(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        let log = &mut sim.state.gauges;
        if log.names.is_empty() {
            return Ok(());
        }
        let last = log.times.last().copied();
        let path = self.dir.join(GAUGES);
        let lead = self.lead();
        self.lead_writes(|| append_gauges(&path, log).map_err(RunError::io(&path)))?;
        if !lead {
            log.moved_to_disk(0);
        }
        let last = last.or(self.gauge_rows.map(|(_, t)| t)).unwrap_or(0.0);
        self.gauge_rows = Some((log.total_rows(), last));
        Ok(())
    }

    /// The checkpoint, where the run keeps them: in one process one file; on the ranks
    /// every piece, then (once all are whole) rank 0's manifest.
    fn checkpoint(&mut self, sim: &Simulation) -> Result<(), RunError> {
        let Some(c) = &self.checkpoints else {
            return Ok(());
        };
        let wall_s = c.wall_before + c.began.elapsed().as_secs_f64();
        let (fingerprint, keep) = (c.fingerprint.clone(), c.keep);
        let written = (self.count, wall_s);
        match self.world.clone() {
            None => restart::save(&self.dir, sim, &fingerprint, written, keep)?,
            Some(world) => {
                let wrote = restart::save_piece(&self.dir, sim, &fingerprint, world.rank());
                self.together(wrote)?;
                let pairs = world.sum_u64(sim.state.stats.pairs);
                let ranks = (world.size(), pairs);
                self.lead_writes(|| {
                    restart::save_manifest(&self.dir, sim, &fingerprint, written, ranks, keep)
                })?;
            }
        }
        if let Some(c) = &mut self.checkpoints {
            c.last = Some(sim.state.step);
            if let Some((_, last)) = &mut c.every_wall {
                *last = Instant::now();
            }
        }
        Ok(())
    }

    /// A file of the whole run, written by rank 0 (by the one process) alone; every
    /// rank learns whether it was.
    fn lead_writes(&self, write: impl FnOnce() -> Result<(), RunError>) -> Result<(), RunError> {
        let wrote = match self.lead() {
            true => write(),
            false => Ok(()),
        };
        self.together(wrote)
    }

    /// `x` summed over the ranks (itself in one process).
    fn sum(&self, x: u64) -> u64 {
        self.world.as_ref().map_or(x, |w| w.sum_u64(x))
    }

    /// Whether every rank's write succeeded: this rank's error, or one that says how
    /// many others failed (each reports its own), so that every rank stops together.
    fn together(&self, wrote: Result<(), RunError>) -> Result<(), RunError> {
        let Some(world) = &self.world else {
            return wrote;
        };
        let failed = world.sum_u64(wrote.is_err() as u64);
        match wrote {
            Ok(()) if failed > 0 => Err(RunError::Other(format!(
                "rank {}: stopped with the run, since {failed} other rank(s) could not write \
                 their files (each says why)",
                world.rank()
            ))),
            wrote => wrote,
        }
    }
}

/// Brings the host's columns up to date for a write; never a snapshot or a checkpoint
/// of what a failed device gave back.
fn synced(sim: &mut Simulation) -> Result<(), RunError> {
    sim.sync();
    match sim.device_fault() {
        Some(fault) => Err(fault.into()),
        None => Ok(()),
    }
}

impl Observer for Recorder {
    fn start(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        if self.resumed {
            self.clock = Clock::after(self.clock.interval(), sim.state.time);
            return Ok(());
        }
        self.clock.tick(sim.state.time);
        if self.checkpoints.is_some() {
            let dir = self.dir.clone();
            self.lead_writes(|| restart::forget_later(&dir, None))?;
        }
        self.write(sim, true)
    }

    fn after_step(&mut self, sim: &mut Simulation, _began: f64) -> Result<(), RunError> {
        if self.clock.tick(sim.state.time) {
            self.write(sim, true)?;
        } else if self.wall_due() {
            synced(sim)?;
            self.gauges(sim)?;
            self.checkpoint(sim)?;
            let s = &sim.state;
            self.log(format!(
                "t = {:.6} s, step {}, checkpoint on the wall clock",
                s.time, s.step
            ));
            let flushed = self.flush();
            self.together(flushed)?;
        }
        Ok(())
    }

    fn failed(&mut self, _sim: &mut Simulation, error: &StepError) -> Result<(), RunError> {
        self.log(format!("error: {error}"));
        self.flush()
    }

    /// The end state too, so that a later restart can take the run further.
    fn finish(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        match &self.checkpoints {
            Some(c) if c.last != Some(sim.state.step) => self.write(sim, false),
            _ => Ok(()),
        }
    }
}
