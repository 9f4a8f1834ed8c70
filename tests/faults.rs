//! What a run does when its machine, not its physics, stops it: a scheduler's SIGTERM
//! (a checkpoint and the command to go on, for `sluice run` and `sluice validate`), a
//! second signal (out at once, the last
//! checkpoint whole), a second run into a folder a run is writing (refused).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod command;
mod launch;
mod scratch;

use command::{p, sluice, sluice_ok};
use launch::BIN;
use scratch::Scratch;
use sluice_engine::output::Checkpoint;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dam_break_2d.ron");
const COMMON: [&str; 3] = ["--dp=0.01", "--end-time=0.6", "--threads=2"];

/// `sluice run` of the dam break into `out`, left running.
fn start(out: &Path) -> Child {
    Command::new(BIN)
        .args(["run", SCENE, "--out", p(out)])
        .args(COMMON)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start sluice")
}

/// Waits until the run in `out` has logged `n` snapshots.
fn wait_for_snapshots(out: &Path, n: usize) {
    let start = Instant::now();
    loop {
        let logged = std::fs::read_to_string(out.join("run.log"))
            .map(|t| t.lines().filter(|l| l.contains("snap_")).count())
            .unwrap_or(0);
        if logged >= n {
            return;
        }
        assert!(start.elapsed() < Duration::from_secs(120), "no snapshots");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(status.success());
}

/// Every particle column, and the clock, of the checkpoint in `dir`.
fn state(dir: &Path) -> (u64, u64, Vec<Vec<u8>>) {
    let c = Checkpoint::read(&dir.join("checkpoint.bin")).expect("a whole checkpoint");
    let p = &c.particles;
    let columns = vec![
        bytemuck::cast_slice(&p.pos).to_vec(),
        bytemuck::cast_slice(&p.vel).to_vec(),
        bytemuck::cast_slice(&p.rho).to_vec(),
        bytemuck::cast_slice(&p.id).to_vec(),
    ];
    (c.header.step, c.header.time.to_bits(), columns)
}

/// A SIGTERM ends the run at the end of its step with exit status 143, a checkpoint of
/// that step and the command that goes on; going on ends as the run never stopped.
#[test]
fn a_sigtermed_run_restarts_and_ends_bit_identical() {
    let dir = Scratch::new("faults", "sigterm");
    let (whole, stopped) = (dir.path().join("whole"), dir.path().join("stopped"));
    let mut args = vec!["run", SCENE, "--out", p(&whole)];
    args.extend(COMMON);
    sluice_ok(&args);

    let child = start(&stopped);
    wait_for_snapshots(&stopped, 4);
    signal(&child, "TERM");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert!(stderr.contains("stopped by SIGTERM at step"), "{stderr}");
    let restart = format!("--restart {}", stopped.display());
    assert!(
        stderr.contains(&restart) && stderr.contains("--dp 0.01"),
        "{stderr}"
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("steps"));
    let (at, t, _) = state(&stopped);
    assert!(
        f64::from_bits(t) < 0.6,
        "stopped at t = {}",
        f64::from_bits(t)
    );
    let log = std::fs::read_to_string(stopped.join("run.log")).unwrap();
    assert!(
        log.contains(&format!("step {at},")),
        "the checkpoint's step is logged"
    );

    let mut args = vec!["run", SCENE, "--restart", p(&stopped)];
    args.extend(COMMON);
    sluice_ok(&args);
    assert_eq!(state(&stopped), state(&whole));
}

/// `sluice validate` of the 2D slice over 0-0.6 s into `out`, with `more` arguments.
fn validate_args<'a>(out: &'a Path, more: &[&'a str]) -> Vec<&'a str> {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spheric_test2_2d.ron");
    let experiment = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/data/spheric_test2/test_case_2_exp_data.dat"
    );
    let mut args = vec![
        "validate",
        scene,
        "--experiment",
        experiment,
        "--out",
        p(out),
    ];
    args.extend(["--dp=0.025", "--window=0,0.6"]);
    args.extend(more);
    args
}

/// The gauges a validation's run recorded, and the state it ended in.
fn scored(out: &Path) -> (serde_json::Value, (u64, u64, Vec<Vec<u8>>)) {
    let run = out.join("dp_0.025");
    let record = std::fs::read_to_string(run.join("record.json")).expect("a run record");
    let record: serde_json::Value = serde_json::from_str(&record).unwrap();
    (record["gauges"].clone(), state(&run))
}

/// A SIGTERM (a scheduler's time limit) stops `sluice validate` as it stops `sluice run`:
/// at the end of a step, exit status 143, the run's checkpoint written and no score;
/// `--resume` then goes on and records the gauges and end state of a run never stopped.
#[test]
fn a_sigtermed_validation_resumes_as_one_never_stopped() {
    let dir = Scratch::new("faults", "validate");
    let (whole, stopped) = (dir.path().join("whole"), dir.path().join("stopped"));
    sluice_ok(&validate_args(&whole, &[]));

    let child = Command::new(BIN)
        .args(validate_args(&stopped, &[]))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start sluice validate");
    let run = stopped.join("dp_0.025");
    let start = Instant::now();
    while std::fs::read_to_string(run.join("run.log")).map_or(0, |t| t.lines().count()) < 4 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
    signal(&child, "TERM");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert!(
        stderr.contains("stopped by SIGTERM at step") && stderr.contains("--resume"),
        "{stderr}"
    );
    assert!(!run.join("record.json").exists() && !stopped.join("validation.json").exists());
    let (_, t, _) = state(&run);
    assert!(
        f64::from_bits(t) < 0.6,
        "stopped at t = {}",
        f64::from_bits(t)
    );

    let resumed = sluice(&validate_args(&stopped, &["--resume"]));
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{stderr}");
    assert!(stderr.contains("going on from the checkpoint"), "{stderr}");
    assert_eq!(scored(&stopped), scored(&whole));
}

/// Two signals in a row: the second ends the process at once. Whatever it was
/// writing, the checkpoint on disk is whole, and the next run into the folder starts
/// with no temporary file of the killed one left.
#[test]
fn a_second_signal_exits_at_once_and_leaves_the_checkpoint_whole() {
    let dir = Scratch::new("faults", "twice");
    let out = dir.path().join("run");
    let child = start(&out);
    wait_for_snapshots(&out, 3);
    signal(&child, "INT");
    signal(&child, "INT");
    let ended = child.wait_with_output().unwrap();
    assert_eq!(ended.status.code(), Some(130));
    state(&out);
    let mut args = vec!["run", SCENE, "--restart", p(&out)];
    args.extend(COMMON);
    sluice_ok(&args);
    let partial = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(".sluice-partial-")
        })
        .count();
    assert_eq!(partial, 0);
}

/// A second run into the folder of a running one is refused, naming the first's
/// process, and writes nothing there; once the first has ended the folder is free.
#[test]
fn a_second_run_into_a_locked_folder_is_refused() {
    let dir = Scratch::new("faults", "locked");
    let out = dir.path().join("run");
    let first = start(&out);
    wait_for_snapshots(&out, 1);
    let mut args = vec!["run", SCENE, "--out", p(&out)];
    args.extend(COMMON);
    let second = sluice(&args);
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("(process {})", first.id())),
        "{stderr}"
    );
    signal(&first, "KILL");
    first.wait_with_output().unwrap();
    let again = sluice(&[
        "run",
        SCENE,
        "--out",
        p(&out),
        "--dp=0.02",
        "--end-time=0.01",
    ]);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
}

/// The sizes of the files in `dir`, largest first.
fn sizes(dir: &Path) -> Vec<u64> {
    let mut sizes: Vec<u64> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| e.metadata().unwrap().len())
        .collect();
    sizes.sort_unstable_by(|a, b| b.cmp(a));
    sizes
}

/// A shipped scene with `from` replaced by `to`, written into `dir` as `name`.
fn variant(dir: &Scratch, scene: &str, (from, to): (&str, &str), name: &str) -> PathBuf {
    let text = std::fs::read_to_string(scene).unwrap().replace(from, to);
    assert!(text.contains(to), "{scene} has no `{from}`");
    dir.write(name, &text)
}

/// A disk that fills: with the file size limited (RLIMIT_FSIZE, SIGXFSZ ignored, so a
/// write past it fails with EFBIG) to what `gauges.csv` holds after 700 of its 1000
/// rows and part of the next (more than any snapshot or checkpoint), the run to 1 s stops at the append that
/// passes it. It names the file and the OS error, cuts the file back to its last whole
/// row, leaves no partial file, and keeps its last checkpoint whole; going on from it
/// without the limit ends as the run never stopped, its `gauges.csv` byte for byte.
#[test]
fn a_run_out_of_disk_stops_with_its_last_checkpoint_whole() {
    use std::os::unix::process::CommandExt;
    let dir = Scratch::new("faults", "full");
    let path = |n: &str| dir.path().join(n);
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spheric_test2_2d.ron");
    let args = |out: &Path| {
        ["run", scene, "--dp=0.04", "--end-time=1.0", "--out", p(out)].map(str::to_owned)
    };
    let whole = path("whole");
    sluice_ok(&args(&whole).each_ref().map(String::as_str));
    let gauges = std::fs::read_to_string(whole.join("gauges.csv")).unwrap();
    // Mid-row, so that the failed append has written part of a row.
    let limit: u64 = gauges
        .lines()
        .take(701)
        .map(|l| l.len() as u64 + 1)
        .sum::<u64>()
        + 20;
    assert!(
        sizes(&whole)[0] == gauges.len() as u64 && limit > sizes(&whole)[1],
        "the gauges are what fills the disk"
    );
    let full = path("full");
    let mut child = Command::new(BIN);
    child.args(args(&full));
    // SAFETY: between fork and exec the closure calls only async-signal-safe functions
    // (signal, setrlimit) and allocates nothing.
    unsafe {
        child.pre_exec(move || {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let cap = libc::rlimit {
                rlim_cur: limit,
                rlim_max: limit,
            };
            match libc::setrlimit(libc::RLIMIT_FSIZE, &cap) {
                0 => Ok(()),
                _ => Err(std::io::Error::last_os_error()),
            }
        });
    }
    let out = child
        .output()
        .expect("start sluice under a file-size limit");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("File too large"), "{stderr}");
    assert!(
        stderr.contains(p(&full.join("gauges.csv"))),
        "names the file: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    let leftover: Vec<_> = std::fs::read_dir(&full)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".sluice-partial-"))
        .collect();
    assert!(leftover.is_empty(), "{leftover:?}");
    let cut = std::fs::read_to_string(full.join("gauges.csv")).unwrap();
    assert!(
        gauges.starts_with(&cut) && cut.ends_with('\n') && (cut.len() as u64) < limit,
        "gauges.csv is cut back to its last whole row"
    );
    let (_, t, _) = state(&full);
    let t = f64::from_bits(t);
    assert!((0.5..0.8).contains(&t), "the last checkpoint is at t = {t}");

    let mut again = args(&full).to_vec();
    again.extend(["--restart".to_owned(), p(&full).to_owned()]);
    sluice_ok(&again.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(state(&full), state(&whole));
    assert_eq!(
        std::fs::read_to_string(full.join("gauges.csv")).unwrap(),
        gauges
    );
}

/// A scheduler that kills without a warning signal: with `checkpoint_every_wall` the
/// run checkpoints on the wall clock between its outputs (here it has none after the
/// first), so a SIGKILL loses only the steps since the last, and going on from it ends
/// as the run never stopped.
#[test]
fn checkpoints_on_the_wall_clock_bound_what_a_kill_loses() {
    let dir = Scratch::new("faults", "wall");
    let wall = (
        "output_interval: 0.02,",
        "output_interval: 10.0, checkpoint_every_wall: Some(0.3),",
    );
    let scene = variant(&dir, SCENE, wall, "wall.ron");
    let (whole, killed) = (dir.path().join("whole"), dir.path().join("killed"));
    let mut args = vec!["run", p(&scene), "--out", p(&whole)];
    args.extend(COMMON);
    sluice_ok(&args);

    let child = Command::new(BIN)
        .args(["run", p(&scene), "--out", p(&killed)])
        .args(COMMON)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let on_the_clock = |t: String| t.matches("checkpoint on the wall clock").count();
    while std::fs::read_to_string(killed.join("run.log")).map_or(0, on_the_clock) < 2 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no wall-clock checkpoint"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    signal(&child, "KILL");
    child.wait_with_output().unwrap();
    let (at, t, _) = state(&killed);
    assert!(at > 0 && f64::from_bits(t) < 0.6, "checkpoint at step {at}");

    let mut args = vec!["run", p(&scene), "--restart", p(&killed)];
    args.extend(COMMON);
    sluice_ok(&args);
    assert_eq!(state(&killed), state(&whole));
}

/// A scene too big for the process's memory (here the address space is limited to
/// 2 GiB, as `ulimit -v` does) is refused at once, before its columns are allocated,
/// with what it needs, what the limit allows and the dp that would fit; without the
/// check the allocation failed minutes in, with SIGABRT.
/// A checkpoint that turns out bad is not the only one: with `keep_checkpoints:
/// Some(3)` the run keeps its three newest. Damaged on disk, the last is refused with
/// the kept ones named; going on from the one before ends as the run never stopped,
/// its gauges included, and drops the kept checkpoint it replaced.
#[test]
fn a_damaged_last_checkpoint_leaves_the_kept_ones_to_go_on_from() {
    let dir = Scratch::new("faults", "keep");
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spheric_test2_2d.ron");
    let keep = (
        "output_interval: 0.05,",
        "output_interval: 0.05, keep_checkpoints: Some(3),",
    );
    let scene = variant(&dir, shipped, keep, "keep.ron");
    let (whole, damaged) = (dir.path().join("whole"), dir.path().join("damaged"));
    fn args<'a>(scene: &'a Path, out: &'a Path) -> [&'a str; 6] {
        [
            "run",
            p(scene),
            "--dp=0.04",
            "--end-time=0.4",
            "--out",
            p(out),
        ]
    }
    sluice_ok(&args(&scene, &whole));
    sluice_ok(&args(&scene, &damaged));
    let kept = |d: &Path| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with("checkpoint_"))
            .collect();
        names.sort();
        names
    };
    let names = kept(&damaged);
    assert_eq!(names.len(), 3, "{names:?}");
    let last = std::fs::read(damaged.join("checkpoint.bin")).unwrap();
    assert_eq!(std::fs::read(damaged.join(&names[2])).unwrap(), last);

    // A flipped bit in a density, on disk: the newest kept name is the same file.
    let mut bad = last.clone();
    let at = bad.len() - 100;
    bad[at] ^= 0x10;
    std::fs::write(damaged.join("checkpoint.bin"), &bad).unwrap();
    let restart = |from: &Path| {
        let mut a = args(&scene, &damaged).to_vec();
        a.extend(["--restart", p(from)]);
        sluice(&a)
    };
    let out = restart(&damaged);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for older in &names[..2] {
        assert!(stderr.contains(older.as_str()), "names {older}: {stderr}");
    }
    assert!(!stderr.contains(names[2].as_str()), "{stderr}");

    let out = restart(&damaged.join(&names[1]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(state(&damaged), state(&whole));
    let gauges = |d: &Path| std::fs::read(d.join("gauges.csv")).unwrap();
    assert_eq!(gauges(&damaged), gauges(&whole));
    assert_eq!(kept(&damaged), kept(&whole));
}

/// The disk up front: what a run will write is estimated from the scene before its
/// first step, each file within 10% of what the run then writes (the gauges within
/// 30%: their text is as long as the values), and a run that will not fit on its
/// file system is warned, on stderr and in its log, with both figures.
#[test]
fn what_a_run_will_write_is_known_and_a_shortfall_warned() {
    let dir = Scratch::new("faults", "disk");
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spheric_test2_2d.ron");
    let out = dir.path().join("run");
    sluice_ok(&["run", shipped, "--dp=0.04", "--out", p(&out)]);
    let plan = sluice_ok(&["plan", shipped, "--dp=0.04"]);
    let line = plan
        .lines()
        .find(|l| l.starts_with("disk: "))
        .expect("a disk line");
    let numbers: Vec<u64> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    let [_, snapshots, snapshot, checkpoint, gauges] = numbers[..] else {
        panic!("{line}");
    };
    // To the scene's end time, 1 s: 21 outputs at 0.05 s.
    assert_eq!(snapshots, 21, "{line}");
    let size = |name: &str| std::fs::metadata(out.join(name)).unwrap().len() as f64;
    let near =
        |estimate: u64, actual: f64, within: f64| (estimate as f64 / actual - 1.0).abs() < within;
    assert!(near(snapshot, size("snap_00000.vtp"), 0.1), "{line}");
    assert!(near(checkpoint, size("checkpoint.bin"), 0.1), "{line}");
    assert!(near(gauges, size("gauges.csv"), 0.3), "{line}");

    // A million snapshots of 100k particles: terabytes, more than this disk has.
    let huge = (
        "end_time: 1.0,\n        output_interval: 0.05,",
        "end_time: 1000.0,\n        output_interval: 0.001,",
    );
    let scene = variant(&dir, shipped, huge, "huge.ron");
    let big = dir.path().join("big");
    let run = sluice(&[
        "run",
        p(&scene),
        "--dp=0.0025",
        "--steps=1",
        "--out",
        p(&big),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "a warning, not a refusal: {stderr}");
    let warning = stderr
        .lines()
        .find(|l| l.starts_with("warning: this run will write about "))
        .unwrap_or_else(|| panic!("{stderr}"));
    assert!(
        warning.contains(p(&big)) && warning.contains(" free"),
        "{warning}"
    );
    assert!(warning.contains("1000001 snapshots"), "{warning}");
    let log = std::fs::read_to_string(big.join("run.log")).unwrap();
    assert!(log.contains(warning), "{log}");
}

#[test]
fn a_scene_too_big_for_memory_is_refused_before_it_allocates() {
    use std::os::unix::process::CommandExt;
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spheric_test2.ron");
    let mut child = Command::new(BIN);
    child.args(["run", scene, "--dp=0.002", "--no-output"]);
    // SAFETY: between fork and exec the closure calls only setrlimit, which is
    // async-signal-safe, and allocates nothing.
    unsafe {
        child.pre_exec(|| {
            let cap = libc::rlimit {
                rlim_cur: 2 << 30,
                rlim_max: 2 << 30,
            };
            match libc::setrlimit(libc::RLIMIT_AS, &cap) {
                0 => Ok(()),
                _ => Err(std::io::Error::last_os_error()),
            }
        });
    }
    let start = Instant::now();
    let out = child
        .output()
        .expect("start sluice under an address-space limit");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for words in ["need about", "address-space limit", "a dp of about"] {
        assert!(stderr.contains(words), "{words}: {stderr}");
    }
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
}

/// `sluice plan`'s estimate of the peak memory against the peak a run reaches (the
/// summary's resident high-water mark), at 36k and 459k particles: within 20%.
#[test]
fn the_memory_estimate_holds_the_measured_peak_within_20_percent() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spheric_test2.ron");
    for dp in ["0.03", "0.012"] {
        let plan = sluice_ok(&["plan", scene, "--dp", dp]);
        let estimate: f64 = plan
            .lines()
            .find_map(|l| l.strip_prefix("memory: about "))
            .and_then(|l| l.split(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no estimate in:\n{plan}"));
        let run = sluice_ok(&[
            "run",
            scene,
            "--dp",
            dp,
            "--steps=2",
            "--no-output",
            "--json",
        ]);
        let line = run.lines().find(|l| l.starts_with('{')).expect("a summary");
        let summary: serde_json::Value = serde_json::from_str(line).unwrap();
        let peak = summary["peak_rss_bytes"].as_f64().expect("a peak");
        let ratio = estimate / peak;
        assert!(
            (0.8..1.2).contains(&ratio),
            "dp {dp}: {estimate} against {peak}"
        );
    }
}
