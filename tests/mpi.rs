//! `mpirun -np N sluice run`, built with the `mpi` feature (`cargo test --features mpi
//! --test mpi`; `.ci/run` installs Open MPI for it): the ranks run the same step as
//! one process, so the run takes the same steps with the same dt range to the same
//! end. `tests/distributed.rs` holds every particle to one process's, bit for bit, with
//! the ranks as threads.
#![cfg(feature = "mpi")]

use std::process::Command;

use serde_json::Value;

mod launch;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The JSON summary of `sluice run SCENE --no-output --json` over `ranks` MPI ranks
/// (1: without mpirun).
fn summary(ranks: usize, scene: &str, extra: &[&str]) -> Value {
    let mut args: Vec<&str> = vec!["run", scene, "--no-output", "--json", "--threads", "1"];
    args.extend(extra);
    let out = if ranks == 1 {
        launch::sluice_in(std::path::Path::new(ROOT), &args)
    } else {
        Command::new("mpirun")
            .args(["--oversubscribe", "-np", &ranks.to_string(), launch::BIN])
            .args(&args)
            .current_dir(ROOT)
            // Open MPI refuses root unless told twice; CI runs as root.
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .env("WGPU_BACKEND", "vulkan")
            .output()
            .expect("start mpirun (Open MPI's openmpi-bin)")
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{ranks} ranks: {stdout}\n{stderr}");
    let lines: Vec<&str> = stdout.lines().filter(|l| l.starts_with('{')).collect();
    assert_eq!(lines.len(), 1, "one summary, from rank 0:\n{stdout}");
    serde_json::from_str(lines[0]).unwrap()
}

/// The summary fields a bit-identical run reproduces.
fn clock(s: &Value) -> Vec<String> {
    [
        "steps",
        "simulated_s",
        "dt_min",
        "dt_max",
        "excluded",
        "fluid",
        "boundary",
    ]
    .iter()
    .map(|f| s[f].to_string())
    .collect()
}

/// The 2D dam break to 0.08 s (about 2,000 steps, Shepard filters and Euler steps
/// among them) and SPHERIC Test 2 at dp 0.05 to 0.3 s (its gauges collected over the
/// ranks) on 2 and 4 ranks (oversubscribed on a 2-core machine).
#[test]
fn two_and_four_ranks_take_the_steps_of_one_process() {
    let cases: [(&str, &[&str]); 2] = [
        ("scenes/dam_break_2d.ron", &["--end-time", "0.08"]),
        (
            "scenes/spheric_test2.ron",
            &["--end-time", "0.3", "--dp", "0.05"],
        ),
    ];
    for (scene, extra) in cases {
        let one = summary(1, scene, extra);
        for ranks in [2, 4] {
            let many = summary(ranks, scene, extra);
            assert_eq!(clock(&many), clock(&one), "{scene}, {ranks} ranks");
        }
    }
}

#[test]
fn more_ranks_than_the_scene_has_slabs_is_refused() {
    let out = Command::new("mpirun")
        .args([
            "--oversubscribe",
            "-np",
            "2",
            launch::BIN,
            "run",
            "scenes/dam_break_2d.ron",
            "--no-output",
            "--dp",
            "0.2",
        ])
        .current_dir(ROOT)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .output()
        .expect("start mpirun");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("2 MPI ranks") && stderr.contains("the most that fit is 1"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}
