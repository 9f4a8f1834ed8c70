//! Running the `sluice` binary from a test.

use std::path::Path;
use std::process::{Command, Output, Stdio};

pub const BIN: &str = env!("CARGO_BIN_EXE_sluice");

/// Runs `sluice args` (Vulkan only, so no GL probe's noise), with no input.
pub fn sluice(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .env("WGPU_BACKEND", "vulkan")
        .stdin(Stdio::null())
        .output()
        .expect("start sluice")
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
