//! `mpirun -np N sluice run`, built with the `mpi` feature (`cargo test --features mpi
//! --test mpi`; `.ci/run` installs Open MPI for it): the ranks run the same step as
//! one process, so the run takes the same steps with the same dt range to the same
//! end. `tests/distributed.rs` holds every particle to one process's, bit for bit, with
//! the ranks as threads.
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;
use sluice_engine::output::Checkpoint;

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
/// among them), SPHERIC Test 2 at dp 0.05 to 0.3 s (its gauges collected over the
/// ranks) and its modern 2D slice (Symplectic, mDBC, density diffusion) at dp 0.01 to
/// 0.1 s, on 2 and 4 ranks (oversubscribed on a 2-core machine); the modern slice on 2
/// ranks with `--overlap` too, its refreshes posted as buffered sends.
#[test]
fn two_and_four_ranks_take_the_steps_of_one_process() {
    let cases: [(&str, &[&str]); 3] = [
        ("scenes/dam_break_2d.ron", &["--end-time", "0.08"]),
        (
            "scenes/spheric_test2.ron",
            &["--end-time", "0.3", "--dp", "0.05"],
        ),
        (
            "scenes/spheric_test2_2d_modern.ron",
            &["--end-time", "0.1", "--dp", "0.01"],
        ),
    ];
    for (scene, extra) in cases {
        let one = summary(1, scene, extra);
        for ranks in [2, 4] {
            let many = summary(ranks, scene, extra);
            assert_eq!(clock(&many), clock(&one), "{scene}, {ranks} ranks");
        }
        if scene.ends_with("modern.ron") {
            let overlapped = summary(2, scene, &[extra, &["--overlap"]].concat());
            assert_eq!(clock(&overlapped), clock(&one), "{scene}, --overlap");
        }
    }
}

/// `--backend gpu` under `mpirun`: each rank opens the GPU of its local rank (on a
/// machine with a software adapter only, that one, shared), and 2 ranks take the steps
/// of one process on the GPU. Without an adapter it says SKIPPED, unless
/// SLUICE_REQUIRE_GPU is set.
#[test]
fn ranks_on_the_gpu_take_the_steps_of_one_process_on_the_gpu() {
    let scene = "scenes/dam_break_2d.ron";
    let extra = ["--end-time", "0.05", "--dp", "0.02", "--backend", "gpu"];
    let probe = launch::sluice_in(
        Path::new(ROOT),
        &["run", scene, "--backend=gpu", "--no-output", "--steps=1"],
    );
    let stderr = String::from_utf8_lossy(&probe.stderr);
    if stderr.contains("no GPU adapter") && std::env::var_os("SLUICE_REQUIRE_GPU").is_none() {
        println!("SKIPPED ranks_on_the_gpu_take_the_steps_of_one_process_on_the_gpu: {stderr}");
        return;
    }
    let one = summary(1, scene, &extra);
    let two = summary(2, scene, &extra);
    assert_eq!(clock(&two), clock(&one));
}

#[test]
fn more_ranks_than_the_scene_has_slabs_is_refused() {
    let out = Command::new("mpirun")
        .args([
            "--oversubscribe",
            "-np",
            "4",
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
        stderr.contains("4 ranks:") && stderr.contains("the most that fit is 3"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// Rank 0 writes `gauges.csv` and `run.log` beside the snapshots' `.pvtp` and the
/// checkpoint's manifest: the gauges of `spheric_test2` at dp 0.05 to 0.3 s on 2 ranks are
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
    for file in [
        "run.log",
        "checkpoint.bin",
        "snap_00000.pvtp",
        "snap_00000/0001.vtp",
    ] {
        assert!(two.join(file).exists(), "{file}");
    }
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

/// The 2D dam break at dp 0.01 on one thread a rank, writing into `out` (any more
/// arguments after).
fn dam_break(out: &Path, more: &[&str]) -> Vec<std::ffi::OsString> {
    [
        "run",
        "scenes/dam_break_2d.ron",
        "--dp",
        "0.01",
        "--threads",
        "1",
        "--out",
    ]
    .iter()
    .map(Into::into)
    .chain([out.as_os_str().to_owned()])
    .chain(more.iter().map(Into::into))
    .collect()
}

fn mpirun_ok(ranks: usize, args: &[std::ffi::OsString]) {
    let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    let out = mpirun(ranks, &args);
    assert!(
        out.status.success(),
        "{ranks} ranks: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The process of `rank` among those writing into `out`.
fn rank_process(out: &Path, rank: usize) -> Option<String> {
    let want = format!("OMPI_COMM_WORLD_RANK={rank}");
    std::fs::read_dir("/proc").ok()?.flatten().find_map(|e| {
        let cmdline = std::fs::read(e.path().join("cmdline")).ok()?;
        let environ = std::fs::read(e.path().join("environ")).ok()?;
        let has = |bytes: &[u8], s: &str| bytes.split(|&b| b == 0).any(|w| w == s.as_bytes());
        let ours = has(&cmdline, out.to_str()?) && has(&cmdline, launch::BIN);
        (ours && has(&environ, &want)).then(|| e.file_name().to_string_lossy().into_owned())
    })
}

/// Every particle's (id, position bits) in the checkpoint of `dir`, by id; its time.
fn checkpoint(dir: &Path) -> (f64, Vec<(u32, [u32; 3])>) {
    let c = Checkpoint::read(&dir.join("checkpoint.bin")).expect("a whole checkpoint");
    let p = &c.particles;
    let mut bits: Vec<_> = (0..p.len())
        .map(|i| (p.id[i], p.pos[i].to_array().map(f32::to_bits)))
        .collect();
    bits.sort_by_key(|b| b.0);
    (c.header.time, bits)
}

/// A job that loses a rank mid-run (killed, as when its node dies) ends, and Open MPI
/// takes the other rank with it. The checkpoint left is whole: its manifest names
/// pieces of one step, every one there. Restarted from it on 2 ranks and on 3, the run
/// ends as one process that never stopped, bit for bit.
#[test]
fn a_job_that_loses_a_rank_restarts_from_its_last_whole_checkpoint() {
    let dir = scratch::Scratch::new("mpi", "killed");
    let path = |name: &str| -> PathBuf { dir.path().join(name) };
    let killed = path("killed");
    let args = dam_break(&killed, &["--end-time", "5"]);
    let mut job = Command::new("mpirun")
        .args(["--oversubscribe", "-np", "2", launch::BIN])
        .args(&args)
        .current_dir(ROOT)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start mpirun");
    let snapshots = || {
        std::fs::read_to_string(killed.join("run.log"))
            .map(|t| t.lines().filter(|l| l.contains("snap_")).count())
            .unwrap_or(0)
    };
    let start = Instant::now();
    while snapshots() < 5 {
        assert!(start.elapsed() < Duration::from_secs(300), "no snapshots");
        std::thread::sleep(Duration::from_millis(5));
    }
    let pid = rank_process(&killed, 1).expect("rank 1 runs");
    let status = Command::new("kill").args(["-9", &pid]).status().unwrap();
    assert!(status.success(), "kill rank 1 ({pid})");
    let ended = job.wait().expect("the job ends");
    assert!(!ended.success(), "the job went on without rank 1");
    let log = std::fs::read_to_string(killed.join("run.log")).unwrap();
    assert!(!log.contains("run summary"), "the run ended first:\n{log}");

    let (t, _) = checkpoint(&killed);
    assert!(t > 0.0, "a checkpoint after the start: t = {t}");
    let end = format!("{}", t + 0.03);
    let again = path("again");
    let copied = Command::new("cp")
        .arg("-r")
        .arg(&killed)
        .arg(&again)
        .status();
    assert!(copied.unwrap().success());
    let whole = launch::sluice_in(
        Path::new(ROOT),
        &dam_break(&path("whole"), &["--end-time", &end]),
    );
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    let restart = |dir: &Path| {
        let mut a = dam_break(dir, &["--end-time", &end, "--restart"]);
        a.push(dir.as_os_str().to_owned());
        a
    };
    mpirun_ok(2, &restart(&killed));
    mpirun_ok(3, &restart(&again));
    let want = checkpoint(&path("whole"));
    assert!(want.0 > t);
    assert_eq!(checkpoint(&killed), want, "restarted on 2 ranks");
    assert_eq!(checkpoint(&again), want, "restarted on 3 ranks");
}
