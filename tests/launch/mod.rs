//! Starting the `sluice` binary from a test, the one place that does: Vulkan only (no GL
//! probe's noise), no input, and a backtrace asked for, so that a panic, were there one,
//! could not go unseen.

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output, Stdio};

pub const BIN: &str = env!("CARGO_BIN_EXE_sluice");

/// Runs `sluice args` in `cwd` (a scratch folder, so a default `out/<name>` never lands
/// in the repository) and waits for it.
pub fn sluice_in(cwd: &Path, args: &[impl AsRef<OsStr>]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .env("WGPU_BACKEND", "vulkan")
        .env("RUST_BACKTRACE", "1")
        .stdin(Stdio::null())
        .output()
        .expect("start sluice")
}
