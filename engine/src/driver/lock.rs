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
