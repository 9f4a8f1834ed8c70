//! Restarts: the checkpoint written beside each snapshot, and a run that goes on from
//! the last one (`sluice run --restart DIR`).
//!
//! A distributed run's checkpoint is a manifest, `checkpoint.bin`, naming one piece per
//! rank under `checkpoint_pieces/<step>/`. The pieces of a step go into a folder of
//! their own, so the set the manifest names is never overwritten while it is the last
//! whole one: a job that loses a rank mid-write restarts from the manifest's set, and
//! the folders of older steps go once a newer manifest is in place.

use crate::lanes::Lanes;
use std::path::Path;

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
/// it writes and which backends run it (a run may go on further, elsewhere, or on
/// another device).
pub fn fingerprint(scene: &Scene) -> String {
    let mut s = scene.clone();
    s.run.end_time = 0.0;
    s.run.output = None;
    s.backend = None;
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
pub fn save(
    dir: &Path,
    sim: &Simulation,
    fingerprint: &str,
    snapshots: usize,
    wall_s: f64,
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
    // Pieces of an earlier distributed run into this folder are no checkpoint's now.
    let pieces = dir.join(PIECES);
    match pieces.exists() {
        true => std::fs::remove_dir_all(&pieces).map_err(RunError::io(&pieces)),
        false => Ok(()),
    }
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
/// after every rank has said so), then removes the pieces of every other step.
pub fn save_manifest(
    dir: &Path,
    sim: &Simulation,
    fingerprint: &str,
    snapshots: usize,
    wall_s: f64,
    (ranks, pairs): (usize, u64),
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
    let folder = dir.join(PIECES);
    let current = format!("{step:010}");
    for entry in std::fs::read_dir(&folder).map_err(RunError::io(&folder))? {
        let entry = entry.map_err(RunError::io(&folder))?;
        if entry.file_name() != current.as_str() {
            let old = entry.path();
            std::fs::remove_dir_all(&old).map_err(RunError::io(&old))?;
        }
    }
    Ok(())
}

/// Reads the checkpoint of the run in `dir` and checks that it was made from `scene`.
pub fn load(dir: &Path, scene: &Scene, scene_path: &Path) -> Result<Checkpoint, RunError> {
    let path = dir.join(FILE);
    if !path.exists() {
        return Err(RunError::Input(format!(
            "--restart {}: no {FILE} there (a run writes one with each snapshot; was it \
             run with --no-output, or into another folder?)",
            dir.display()
        )));
    }
    let checkpoint =
        Checkpoint::read(&path).map_err(|e| RunError::Input(format!("{}: {e}", path.display())))?;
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
