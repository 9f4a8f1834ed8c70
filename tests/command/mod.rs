//! Running the `sluice` binary from a test in its own folder, checked. Needs
//! `mod launch;` beside `mod command;` in the test crate.

use std::path::Path;
use std::process::Output;

use crate::launch::sluice_in;

/// Runs `sluice args` in the test's folder.
pub fn sluice(args: &[&str]) -> Output {
    sluice_in(Path::new("."), args)
}

/// Runs `sluice args`; fails the test unless it exits 0 without a panic. Its stdout.
pub fn sluice_ok(args: &[&str]) -> String {
    let out = sluice(args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "sluice {args:?} failed:\n{stdout}\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    stdout
}

pub fn p(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}
