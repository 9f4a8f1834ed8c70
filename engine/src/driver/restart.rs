//! Restarts: the checkpoint written beside each snapshot, and a run that goes on from
//! the last one (`sluice run --restart DIR`).

use crate::lanes::Lanes;
use std::path::Path;

use super::error::RunError;
use crate::output::{Checkpoint, Context, write_atomic, write_checkpoint};
use crate::scene::Scene;
use crate::simulation::Simulation;

const FILE: &str = "checkpoint.bin";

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
        next_due: sim
            .pipeline
            .stages()
            .iter()
            .map(|st| (st.system.info().name.to_owned(), st.next_due()))
            .collect(),
        snapshots,
        wall_s,
    };
    let path = dir.join(FILE);
    write_atomic(&path, |w| write_checkpoint(w, &sim.state, context)).map_err(RunError::io(&path))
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

/// Puts `checkpoint` into a freshly assembled simulation of its scene; returns the
/// number of snapshots written before it and the wall seconds it had cost.
pub fn resume(
    sim: &mut Simulation,
    checkpoint: Checkpoint,
    scene_path: &Path,
) -> Result<(usize, f64), RunError> {
    let names: Vec<&str> = sim
        .pipeline
        .stages()
        .iter()
        .map(|st| st.system.info().name)
        .collect();
    let saved: Vec<&str> = checkpoint
        .header
        .next_due
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    if names != saved {
        return Err(RunError::Input(format!(
            "--restart: the checkpoint's pipeline ({}) is not the one {} assembles now ({})",
            saved.join(", "),
            scene_path.display(),
            names.join(", ")
        )));
    }
    if checkpoint.header.particles > sim.state.particles.len() {
        return Err(RunError::Input(format!(
            "--restart: the checkpoint holds {} particles, more than the scene's {}",
            checkpoint.header.particles,
            sim.state.particles.len()
        )));
    }
    for (stage, (_, due)) in sim
        .pipeline
        .stages_mut()
        .iter_mut()
        .zip(&checkpoint.header.next_due)
    {
        stage.set_next_due(*due);
    }
    let done = (checkpoint.header.snapshots, checkpoint.header.wall_s);
    let written = checkpoint.header.lanes.unwrap_or(Lanes::Scalar);
    if written != sim.state.lanes {
        eprintln!(
            "note: the checkpoint was written with {written} lanes and this run goes on with \
             {}: its sums add in another order, so it will differ in the last bits from a \
             run that was never stopped (--simd {written} reproduces it, where the CPU has it)",
            sim.state.lanes
        );
    }
    checkpoint.restore(&mut sim.state);
    Ok(done)
}
