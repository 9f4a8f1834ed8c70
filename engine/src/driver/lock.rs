//! One run per output folder: an operating-system lock on `run.lock` in it, held while
//! the run writes there. The system releases it when the process ends, however it
//! ends, so a crashed run leaves no stale lock; the file keeps the holder's process id
//! for the message that refuses a second run.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::Path;

use super::error::RunError;

const FILE: &str = "run.lock";

/// The prefix of the temporary files the atomic writer renames into place: one left by
/// a run killed mid-write is not a file of the run.
pub const PARTIAL: &str = ".sluice-partial-";

/// Takes the folder's lock (held until the returned file is dropped), or says which
/// process holds it.
pub fn lock(dir: &Path) -> Result<File, RunError> {
    let path = dir.join(FILE);
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(RunError::io(&path))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            return Err(RunError::Input(format!(
                "{}: another sluice run (process {}) is writing into this folder; wait \
                 for it to end, or give this run another --out",
                dir.display(),
                holder.trim()
            )));
        }
        Err(TryLockError::Error(e)) => return Err(RunError::io(&path)(e)),
    }
    let mark = |f: &mut File| -> std::io::Result<()> {
        f.set_len(0)?;
        f.rewind()?;
        write!(f, "{}", std::process::id())?;
        f.flush()
    };
    mark(&mut file).map_err(RunError::io(&path))?;
    Ok(file)
}

/// The files a run writes into its folder, by name: what `claim` removes of another
/// scene's run.
fn is_output(name: &str) -> bool {
    name == "run.log"
        || name == "gauges.csv"
        || name == "snapshots.pvd"
        || name == "checkpoint.bin"
        || name == "checkpoint_pieces"
        || (name.starts_with("snap_") && !name.contains('.'))
        || (name.starts_with("snap_") && (name.ends_with(".vtp") || name.ends_with(".pvtp")))
        || (name.starts_with("force_") && name.ends_with(".svg"))
}

/// Takes `dir` for a fresh run of the scene `source` names (`Origin::source`): a folder
/// whose run log names another scene is refused, unless `overwrite`, which removes
/// that run's files first. A rerun of the same scene writes over its own files.
pub fn claim(dir: &Path, source: &str, overwrite: bool) -> Result<(), RunError> {
    let log = dir.join("run.log");
    let Ok(text) = std::fs::read_to_string(&log) else {
        return Ok(());
    };
    let theirs = text
        .lines()
        .find(|l| l.starts_with("scene "))
        .and_then(|l| l.split(": ").next())
        .unwrap_or_default();
    // By name: the same scene by another path (relative, absolute) is the same scene.
    let name = |s: &str| s.split(" from ").next().unwrap_or_default().to_owned();
    if theirs.is_empty() || name(theirs) == name(source) {
        return Ok(());
    }
    if !overwrite {
        return Err(RunError::Input(format!(
            "{} holds the output of another run ({theirs}); give this run another --out,              or pass --overwrite to remove that output first",
            dir.display()
        )));
    }
    for entry in std::fs::read_dir(dir).map_err(RunError::io(dir))?.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if !is_output(&name) {
            continue;
        }
        let path = entry.path();
        let removed = match entry.file_type().is_ok_and(|t| t.is_dir()) {
            true => std::fs::remove_dir_all(&path),
            false => std::fs::remove_file(&path),
        };
        removed.map_err(RunError::io(&path))?;
    }
    Ok(())
}

/// Removes what a run killed mid-write left in `dir` and its subfolders (one level):
/// the temporary files of the atomic writer, never renamed into place.
pub fn remove_partial(dir: &Path) -> std::io::Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name();
        if name.to_string_lossy().starts_with(PARTIAL) {
            std::fs::remove_file(&path)?;
        } else if entry.file_type().is_ok_and(|t| t.is_dir()) {
            remove_partial(&path)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_a_folder_is_refused_naming_the_holder() {
        let dir = tempfile::tempdir().unwrap();
        let held = lock(dir.path()).unwrap();
        let refused = lock(dir.path()).unwrap_err().to_string();
        assert!(
            refused.contains(&std::process::id().to_string()),
            "{refused}"
        );
        drop(held);
        lock(dir.path()).expect("free once the first is gone");
    }

    #[test]
    fn partial_files_go_and_whole_ones_stay() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("checkpoint_pieces/0000000010");
        std::fs::create_dir_all(&sub).unwrap();
        for p in [
            dir.path().join(format!("{PARTIAL}a")),
            sub.join(format!("{PARTIAL}b")),
        ] {
            std::fs::write(p, "x").unwrap();
        }
        std::fs::write(sub.join("0000.bin"), "x").unwrap();
        remove_partial(dir.path()).unwrap();
        let left: Vec<_> = walk(dir.path());
        assert_eq!(
            left,
            vec!["checkpoint_pieces/0000000010/0000.bin".to_owned()]
        );
    }

    #[test]
    fn another_scenes_folder_is_taken_only_with_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(
            d.join("run.log"),
            "scene a (2D) from a.ron: 10 fluid\nt = 0\n",
        )
        .unwrap();
        for f in ["snap_00000.vtp", "gauges.csv", "notes.txt"] {
            std::fs::write(d.join(f), "x").unwrap();
        }
        claim(d, "scene a (2D) from ./a.ron", false).expect("its own folder, by another path");
        let refused = claim(d, "scene b (3D) from b.ron", false)
            .unwrap_err()
            .to_string();
        assert!(refused.contains("scene a (2D) from a.ron") && refused.contains("--overwrite"));
        assert!(d.join("snap_00000.vtp").exists());
        claim(d, "scene b (3D) from b.ron", true).unwrap();
        let left: Vec<_> = walk(d);
        assert_eq!(left, vec!["notes.txt".to_owned()]);
    }

    fn walk(dir: &Path) -> Vec<String> {
        let mut out = Vec::new();
        let mut stack = vec![dir.to_owned()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap().flatten() {
                if e.file_type().unwrap().is_dir() {
                    stack.push(e.path());
                } else {
                    let rel = e
                        .path()
                        .strip_prefix(dir)
                        .unwrap()
                        .to_string_lossy()
                        .into_owned();
                    out.push(rel);
                }
            }
        }
        out
    }
}
