//! `run.log`: what a run did, one line per output time. The first output of a run
//! writes it whole (atomically), each later one appends its lines, so an interrupted
//! run leaves the log of its last output and what an output costs does not grow with
//! the run; a restart appends to the log already there.

use std::path::{Path, PathBuf};

use super::error::RunError;
use crate::output::{append_at, write_atomic};

pub struct RunLog {
    path: PathBuf,
    /// Lines not yet in the file.
    pending: String,
    /// The file's length after its last whole write (None before the first).
    written: Option<u64>,
}

impl RunLog {
    pub fn new(dir: &Path) -> RunLog {
        RunLog {
            path: dir.join("run.log"),
            pending: String::new(),
            written: None,
        }
    }

    /// Goes on from the run log already in the folder (a restart).
    pub fn reopen(&mut self) {
        if let Ok(meta) = std::fs::metadata(&self.path) {
            self.written = Some(meta.len());
        }
    }

    pub fn push(&mut self, line: String) {
        self.pending.push_str(&line);
        self.pending.push('\n');
    }

    pub fn flush(&mut self) -> Result<(), RunError> {
        let io = RunError::io(&self.path);
        let len = match self.written {
            None => {
                write_atomic(&self.path, |w| w.write_all(self.pending.as_bytes())).map_err(io)?;
                self.pending.len() as u64
            }
            Some(_) if self.pending.is_empty() => return Ok(()),
            Some(at) => append_at(&self.path, at, self.pending.as_bytes()).map_err(io)?,
        };
        self.written = Some(len);
        self.pending.clear();
        Ok(())
    }
}
