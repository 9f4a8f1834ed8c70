//! `run.log`: what a run did, one line per output time, rewritten whole (atomically)
//! at each, so an interrupted run leaves the log of its last output.

use std::path::{Path, PathBuf};

use super::error::RunError;
use crate::output::write_atomic;

pub struct RunLog {
    path: PathBuf,
    text: String,
}

impl RunLog {
    pub fn new(dir: &Path) -> RunLog {
        RunLog {
            path: dir.join("run.log"),
            text: String::new(),
        }
    }

    /// Goes on from the run log already in the folder (a restart).
    pub fn reopen(&mut self) {
        if let Ok(text) = std::fs::read_to_string(&self.path) {
            self.text = text;
        }
    }

    pub fn push(&mut self, line: String) {
        self.text.push_str(&line);
        self.text.push('\n');
    }

    pub fn flush(&self) -> Result<(), RunError> {
        write_atomic(&self.path, |w| w.write_all(self.text.as_bytes()))
            .map_err(RunError::io(&self.path))
    }
}
