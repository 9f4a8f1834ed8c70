//! `mpirun -np N sluice run`, built with the `mpi` feature (`cargo test --features mpi
//! --test mpi`; `.ci/run` installs Open MPI for it): the ranks run the same step as
//! one process, so the run takes the same steps with the same dt range to the same
//! end. `tests/distributed.rs` holds every particle to one process's, bit for bit, with
//! the ranks as threads.
#![cfg(feature = "mpi")]

use std::process::Command;

use serde_json::Value;

mod launch;
mod scratch;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// `mpirun -np N sluice ARGS` in the repository, as root where CI runs it.
fn mpirun(ranks: usize, args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new("mpirun")
        .args(["--oversubscribe", "-np", &ranks.to_string(), launch::BIN])
        .args(args)
        .current_dir(ROOT)
        // Open MPI refuses root unless told twice; CI runs as root.
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .expect("start mpirun (Open MPI's openmpi-bin)")
}

/// The JSON summary of `sluice run SCENE --no-output --json` over `ranks` MPI ranks
/// (1: without mpirun).
fn summary(ranks: usize, scene: &str, extra: &[&str]) -> Value {
    let mut args: Vec<&str> = vec!["run", scene, "--no-output", "--json", "--threads", "1"];
    args.extend(extra);
    let out = if ranks == 1 {
        launch::sluice_in(std::path::Path::new(ROOT), &args)
    } else {
        let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_ref()).collect();
        mpirun(ranks, &args)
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

/// Rank 0 writes `gauges.csv` and `run.log` (no snapshot, no checkpoint: no rank holds
/// the whole state): the gauges of `spheric_test2` at dp 0.05 to 0.3 s on 2 ranks are
/// one process's, a height or pressure to the digit, a force within 1e-5 of the
/// largest.
#[test]
fn rank_0_writes_the_gauges_of_the_whole_run() {
    let dir = scratch::Scratch::new("mpi", "gauges");
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    let args = |out: &std::path::Path| -> Vec<std::ffi::OsString> {
        [
            "run",
            "scenes/spheric_test2.ron",
            "--dp",
            "0.05",
            "--end-time",
            "0.3",
            "--threads",
            "1",
            "--out",
        ]
        .iter()
        .map(Into::into)
        .chain([out.as_os_str().to_owned()])
        .collect()
    };
    let single = launch::sluice_in(std::path::Path::new(ROOT), &args(&one));
    assert!(
        single.status.success(),
        "{}",
        String::from_utf8_lossy(&single.stderr)
    );
    let a = args(&two);
    let a: Vec<&std::ffi::OsStr> = a.iter().map(|s| s.as_os_str()).collect();
    let many = mpirun(2, &a);
    assert!(
        many.status.success(),
        "{}",
        String::from_utf8_lossy(&many.stderr)
    );
    assert!(two.join("run.log").exists());
    assert!(!two.join("checkpoint.bin").exists() && !two.join("snap_00000.vtp").exists());
    let read = |d: &std::path::Path| -> Vec<Vec<String>> {
        std::fs::read_to_string(d.join("gauges.csv"))
            .unwrap()
            .lines()
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect()
    };
    let (want, got) = (read(&one), read(&two));
    assert_eq!(got.len(), want.len(), "rows");
    assert_eq!(got[0], want[0], "columns");
    let force: Vec<usize> = (0..want[0].len())
        .filter(|&i| want[0][i].starts_with("box_F"))
        .collect();
    let value = |s: &str| s.parse::<f64>().unwrap();
    let largest = want[1..]
        .iter()
        .flat_map(|r| force.iter().map(|&i| value(&r[i]).abs()))
        .fold(0.0, f64::max);
    for (w, g) in want[1..].iter().zip(&got[1..]) {
        for i in 0..w.len() {
            if force.contains(&i) {
                assert!(
                    (value(&w[i]) - value(&g[i])).abs() <= 1e-5 * largest.max(1.0),
                    "{}: {} vs {}",
                    want[0][i],
                    w[i],
                    g[i]
                );
            } else {
                assert_eq!(w[i], g[i], "{} at t = {}", want[0][i], w[0]);
            }
        }
    }
}
