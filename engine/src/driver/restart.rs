//! Restarts: the checkpoint written beside each snapshot, and a run that goes on from
//! the last one (`sluice run --restart DIR`).
//!
//! A distributed run's checkpoint is a manifest, `checkpoint.bin`, naming one piece per
//! rank under `checkpoint_pieces/<step>/`. The pieces of a step go into a folder of
//! their own, so the set the manifest names is never overwritten while it is the last
//! whole one: a job that loses a rank mid-write restarts from the manifest's set, and
//! the folders of older steps go once a newer manifest is in place.

use crate::lanes::Lanes;
use std::path::{Path, PathBuf};

use super::error::RunError;
use crate::output::{
    Checkpoint, Context, Schedule, write_atomic, write_checkpoint, write_manifest,
};
use crate::scene::Scene;
use crate::simulation::Simulation;
use crate::state::SimState;
use crate::system::Category;

const FILE: &str = "checkpoint.bin";
const PIECES: &str = "checkpoint_pieces";

/// Where a run goes on from.
pub enum Resume {
    /// A checkpoint to put into the simulation as assembled: its state is the whole.
    Checkpoint(Box<Checkpoint>),
    /// The state is in already: a distributed run restores the checkpoint into the
    /// whole scene before it cuts it into the ranks' parts (by the rank count of this
    /// run, whatever the count that wrote it). The schedule is what is left to apply.
    Restored(Schedule),
}

impl From<Checkpoint> for Resume {
    fn from(c: Checkpoint) -> Resume {
        Resume::Checkpoint(Box::new(c))
    }
}

/// The scene as a restart must find it again: everything but where it stops, where
/// it writes, which backends run it and how often it keeps checkpoints (a run may go
/// on further, elsewhere, on another device, or keep more of them).
pub fn fingerprint(scene: &Scene) -> String {
    let mut s = scene.clone();
    s.run.end_time = 0.0;
    s.run.output = None;
    s.backend = None;
    // How the run is kept, not what it computes.
    s.run.checkpoint_every_wall = None;
    s.run.keep_checkpoints = None;
    ron::to_string(&s).expect("a scene serialises")
}

/// When each stage that keeps a schedule is next due, by name. The comm systems of a
/// distributed run run every step and keep none, so a checkpoint of one rank count
/// goes on under any other, or in one process.
fn next_due(sim: &Simulation) -> Vec<(String, f64)> {
    sim.pipeline
        .stages()
        .iter()
        .filter(|st| st.system.info().category != Category::Comm)
        .map(|st| (st.system.info().name.to_owned(), st.next_due()))
        .collect()
}

/// Writes `dir/checkpoint.bin` for the state `sim` is in now.
/// Writes `dir/checkpoint.bin` for the state `sim` is in now, and keeps the `keep`
/// newest checkpoints (`keep_newest`).
pub fn save(
    dir: &Path,
    sim: &Simulation,
    fingerprint: &str,
    (snapshots, wall_s): (usize, f64),
    keep: usize,
) -> Result<(), RunError> {
    let context = Context {
        scene: fingerprint,
        next_due: next_due(sim),
        snapshots,
        wall_s,
    };
    let path = dir.join(FILE);
    write_atomic(&path, |w| write_checkpoint(w, &sim.state, context))
        .map_err(RunError::io(&path))?;
    keep_newest(dir, sim.state.step, keep)
}

/// The name of the checkpoint of `step` kept beside `checkpoint.bin`.
pub fn kept_name(step: u64) -> String {
    format!("checkpoint_{step:010}.bin")
}

/// The step of a kept checkpoint's file name.
fn kept_step(name: &str) -> Option<u64> {
    let digits = name.strip_prefix("checkpoint_")?.strip_suffix(".bin")?;
    (digits.len() == 10).then(|| digits.parse().ok())?
}

/// Files of `dir` (or of its `checkpoint_pieces`) whose names `step_of` reads, by step.
fn by_step(dir: &Path, step_of: impl Fn(&str) -> Option<u64>) -> Vec<(u64, PathBuf)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<(u64, PathBuf)> = entries
        .flatten()
        .filter_map(|e| Some((step_of(e.file_name().to_str()?)?, e.path())))
        .collect();
    found.sort();
    found
}

/// The checkpoints kept in `dir` beside its last, oldest first: (step, file).
pub fn kept(dir: &Path) -> Vec<(u64, PathBuf)> {
    by_step(dir, kept_step)
}

/// After the checkpoint of `step` is in place as `checkpoint.bin`: with `keep` over 1
/// it is linked (or copied) as `checkpoint_<step>.bin` too, and the kept ones beyond
/// the `keep` newest go, with the piece folders of a distributed run that no kept
/// checkpoint names (with `keep` 1, all but this step's).
fn keep_newest(dir: &Path, step: u64, keep: usize) -> Result<(), RunError> {
    if keep > 1 {
        let (last, named) = (dir.join(FILE), dir.join(kept_name(step)));
        let _ = std::fs::remove_file(&named);
        if std::fs::hard_link(&last, &named).is_err() {
            let copy = write_atomic(&named, |w| {
                std::io::copy(&mut std::fs::File::open(&last)?, w).map(drop)
            });
            copy.map_err(RunError::io(&named))?;
        }
    }
    let named = kept(dir);
    let (old, newest) = match keep > 1 {
        true => named.split_at(named.len().saturating_sub(keep)),
        false => (named.as_slice(), &[][..]),
    };
    for (_, path) in old {
        std::fs::remove_file(path).map_err(RunError::io(path))?;
    }
    let mut live: Vec<u64> = newest.iter().map(|(s, _)| *s).collect();
    live.push(step);
    remove_pieces(dir, |s| !live.contains(&s))
}

/// Removes the piece folders of the steps `gone` picks.
fn remove_pieces(dir: &Path, gone: impl Fn(u64) -> bool) -> Result<(), RunError> {
    let folder = dir.join(PIECES);
    for (s, path) in by_step(&folder, |n| n.parse().ok()) {
        if gone(s) {
            std::fs::remove_dir_all(&path).map_err(RunError::io(&path))?;
        }
    }
    match std::fs::read_dir(&folder).map(|mut d| d.next().is_none()) {
        Ok(true) => std::fs::remove_dir(&folder).map_err(RunError::io(&folder)),
        _ => Ok(()),
    }
}

/// Forgets the checkpoints of `dir` that a run starting at `step` (None: a fresh run)
/// replaces: those kept of later steps (or all of them), with their pieces.
pub fn forget_later(dir: &Path, step: Option<u64>) -> Result<(), RunError> {
    let later = |s: u64| step.is_none_or(|at| s > at);
    for (s, path) in kept(dir) {
        if later(s) {
            std::fs::remove_file(&path).map_err(RunError::io(&path))?;
        }
    }
    remove_pieces(dir, later)
}

/// The piece of `rank` of the checkpoint at `step`, relative to the run's folder.
fn piece(step: u64, rank: usize) -> String {
    format!("{PIECES}/{step:010}/{rank:04}.bin")
}

/// Writes this rank's piece of a distributed run's checkpoint: its own particles and
/// exclusions, and its clock.
pub fn save_piece(
    dir: &Path,
    sim: &Simulation,
    fingerprint: &str,
    rank: usize,
) -> Result<(), RunError> {
    let path = dir.join(piece(sim.state.step, rank));
    let folder = path.parent().expect("a piece lies in its step's folder");
    std::fs::create_dir_all(folder).map_err(RunError::io(folder))?;
    let context = Context {
        scene: fingerprint,
        next_due: next_due(sim),
        snapshots: 0,
        wall_s: 0.0,
    };
    write_atomic(&path, |w| write_checkpoint(w, &sim.state, context)).map_err(RunError::io(&path))
}

/// Writes the manifest of the checkpoint whose `ranks` pieces are whole on disk (rank 0,
/// after every rank has said so), then keeps the `keep` newest (`keep_newest`).
pub fn save_manifest(
    dir: &Path,
    sim: &Simulation,
    fingerprint: &str,
    (snapshots, wall_s): (usize, f64),
    (ranks, pairs): (usize, u64),
    keep: usize,
) -> Result<(), RunError> {
    let step = sim.state.step;
    let context = Context {
        scene: fingerprint,
        next_due: next_due(sim),
        snapshots,
        wall_s,
    };
    let pieces = (0..ranks).map(|r| piece(step, r)).collect();
    let path = dir.join(FILE);
    write_atomic(&path, |w| {
        write_manifest(w, &sim.state, context, pairs, pieces)
    })
    .map_err(RunError::io(&path))?;
    keep_newest(dir, step, keep)
}

/// The run's folder and the checkpoint to go on from, for `--restart PATH`: a run's
/// folder (its last checkpoint) or one of the checkpoints kept in it.
pub fn target(path: &Path) -> (PathBuf, PathBuf) {
    match path.is_file() {
        true => {
            let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
            (dir.unwrap_or(Path::new(".")).to_owned(), path.to_owned())
        }
        false => (path.to_owned(), path.join(FILE)),
    }
}

/// Whether two paths are one file (a kept checkpoint is a hard link to the last).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let id = |p: &Path| std::fs::metadata(p).map(|m| (m.dev(), m.ino())).ok();
        id(a).is_some() && id(a) == id(b)
    }
    #[cfg(not(unix))]
    {
        a == b
    }
}

/// Reads the checkpoint `--restart PATH` names (`target`) and checks that it was made
/// from `scene`. A damaged one names the earlier checkpoints kept beside it.
pub fn load(at: &Path, scene: &Scene, scene_path: &Path) -> Result<Checkpoint, RunError> {
    let (dir, path) = target(at);
    if !path.exists() {
        return Err(RunError::Input(format!(
            "--restart {}: no {FILE} there (a run writes one with each snapshot; was it \
             run with --no-output, or into another folder?)",
            dir.display()
        )));
    }
    let checkpoint = Checkpoint::read(&path).map_err(|e| {
        let earlier: Vec<String> = kept(&dir)
            .into_iter()
            .rev()
            .filter(|(_, p)| !same_file(p, &path))
            .map(|(step, p)| format!("\n  --restart {} (step {step})", p.display()))
            .collect();
        let hint = match earlier.is_empty() {
            true => String::new(),
            false => format!("\nearlier checkpoints kept there:{}", earlier.concat()),
        };
        RunError::Input(format!("{}: {e}{hint}", path.display()))
    })?;
    let ours = fingerprint(scene);
    let theirs = &checkpoint.header.scene;
    // As scenes, not text: a field the model gained since (with its default) is no
    // difference.
    let same = ron::from_str::<Scene>(theirs).is_ok_and(|s| fingerprint(&s) == ours);
    if !same {
        let at = ours
            .bytes()
            .zip(theirs.bytes())
            .position(|(a, b)| a != b)
            .unwrap_or(ours.len().min(theirs.len()));
        let around = |s: &str| {
            let lo = s.floor_char_boundary(at.saturating_sub(40));
            let hi = s.ceil_char_boundary((at + 40).min(s.len()));
            s[lo..hi].to_owned()
        };
        return Err(RunError::Input(format!(
            "--restart {}: the checkpoint was written by another scene than {} (with this \
             run's overrides); they first differ here:\n  checkpoint: ...{}...\n  this run:   ...{}...",
            dir.display(),
            scene_path.display(),
            around(theirs),
            around(&ours)
        )));
    }
    Ok(checkpoint)
}

/// Puts what `resume` holds into a freshly assembled simulation of its scene; returns
/// the number of snapshots written before it and the wall seconds it had cost.
pub fn resume(
    sim: &mut Simulation,
    resume: Resume,
    scene_path: &Path,
) -> Result<(usize, f64), RunError> {
    let schedule = match resume {
        Resume::Checkpoint(checkpoint) => {
            check_pipeline(sim, &checkpoint.header.next_due, scene_path)?;
            restore(&mut sim.state, *checkpoint)?
        }
        Resume::Restored(schedule) => {
            check_pipeline(sim, &schedule.next_due, scene_path)?;
            schedule
        }
    };
    let scheduled = sim
        .pipeline
        .stages_mut()
        .iter_mut()
        .filter(|st| st.system.info().category != Category::Comm);
    for (stage, (_, due)) in scheduled.zip(&schedule.next_due) {
        stage.set_next_due(*due);
    }
    let written = schedule.lanes.unwrap_or(Lanes::Scalar);
    if written != sim.state.lanes {
        eprintln!(
            "note: the checkpoint was written with {written} lanes and this run goes on with \
             {}: its sums add in another order, so it will differ in the last bits from a \
             run that was never stopped (--simd {written} reproduces it, where the CPU has it)",
            sim.state.lanes
        );
    }
    Ok((schedule.snapshots, schedule.wall_s))
}

/// Puts the particles, clock and logs of `checkpoint` into `state`, built from its
/// scene; the schedule is left for `resume`.
pub fn restore(state: &mut SimState, checkpoint: Checkpoint) -> Result<Schedule, RunError> {
    if checkpoint.header.particles > state.particles.len() {
        return Err(RunError::Input(format!(
            "--restart: the checkpoint holds {} particles, more than the scene's {}",
            checkpoint.header.particles,
            state.particles.len()
        )));
    }
    Ok(checkpoint.restore(state))
}

/// The checkpoint's stages (those that keep a schedule) must be this pipeline's.
fn check_pipeline(
    sim: &Simulation,
    saved: &[(String, f64)],
    scene_path: &Path,
) -> Result<(), RunError> {
    let names: Vec<String> = next_due(sim).into_iter().map(|(n, _)| n).collect();
    let saved: Vec<&str> = saved.iter().map(|(n, _)| n.as_str()).collect();
    if names != saved {
        return Err(RunError::Input(format!(
            "--restart: the checkpoint's pipeline ({}) is not the one {} assembles now ({})",
            saved.join(", "),
            scene_path.display(),
            names.join(", ")
        )));
    }
    Ok(())
}
