//! Whether the `sluice` binary finds a GPU, for the tests that run it there. Needs
//! `mod command;` (and `mod launch;`) beside it in the test crate.

use crate::command::sluice;

/// Whether `sluice` opens a GPU adapter for one step of `scene`; without one, `false`
/// after a SKIPPED line naming `test`, unless SLUICE_REQUIRE_GPU is set (the test then
/// goes on, and fails on the GPU run it asks for).
pub fn gpu_or_skip(scene: &str, test: &str) -> bool {
    let probe = sluice(&["run", scene, "--backend=gpu", "--no-output", "--steps=1"]);
    let stderr = String::from_utf8_lossy(&probe.stderr);
    if stderr.contains("no GPU adapter") && std::env::var_os("SLUICE_REQUIRE_GPU").is_none() {
        println!("SKIPPED {test}: {stderr}");
        return false;
    }
    true
}
