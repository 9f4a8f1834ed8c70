//! Scratch folders for the tests that run the binary.

use std::path::{Path, PathBuf};

/// A folder under the system's temp dir, unique to one test, removed on drop.
pub struct Scratch(PathBuf);

impl Scratch {
    /// `suite` and `test` name the folder, so parallel tests never share one.
    pub fn new(suite: &str, test: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("sluice-{suite}-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create the scratch folder");
        Scratch(dir)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    #[allow(
        dead_code,
        reason = "a test crate that shares this module may write no file"
    )]
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, text).expect("write the scene");
        path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
