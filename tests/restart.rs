//! `sluice run --restart`: a run killed midway, restarted from its last checkpoint,
//! ends in the state of the run that was never interrupted: bit for bit on the CPU,
//! within the parity bound on the GPU.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[path = "common/adapter.rs"]
mod adapter;
mod command;
mod golden;
mod launch;
mod scratch;

use adapter::gpu_or_skip;
use command::{p, sluice, sluice_ok};
use launch::BIN;
use scratch::Scratch;
use sluice_engine::Lanes;
use sluice_engine::output::Checkpoint;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dam_break_2d.ron");

fn snapshot_lines(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("run.log"))
        .map(|t| t.lines().filter(|l| l.contains("snap_")).count())
        .unwrap_or(0)
}

#[test]
fn a_killed_run_restarts_and_ends_bit_identical() {
    let dir = Scratch::new("restart", "killed");
    let whole = dir.path().join("whole");
    let killed = dir.path().join("killed");
    // Scalar lanes: the end state is also compared with a golden one, minted on them.
    let common = [
        "--dp=0.01",
        "--end-time=0.6",
        "--threads=2",
        "--simd=scalar",
    ];
    let mut args = vec!["run", SCENE, "--out", p(&whole)];
    args.extend(common);
    sluice_ok(&args);

    // The same run, killed once a few snapshots are out.
    let mut child = Command::new(BIN)
        .args(["run", SCENE, "--out", p(&killed)])
        .args(common)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start sluice");
    let start = Instant::now();
    while snapshot_lines(&killed) < 6 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no snapshots from the run"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().expect("kill the run");
    child.wait().expect("reap the run");
    let log = std::fs::read_to_string(killed.join("run.log")).unwrap();
    assert!(
        !log.contains("run summary"),
        "the run ended before it was killed:\n{log}"
    );
    let at = Checkpoint::read(&killed.join("checkpoint.bin"))
        .expect("the last checkpoint is whole")
        .header
        .step;

    let mut args = vec!["run", SCENE, "--restart", p(&killed)];
    args.extend(common);
    let out = sluice_ok(&args);
    assert!(out.contains(&format!("restarted at step {at}")), "{out}");

    let a = Checkpoint::read(&whole.join("checkpoint.bin")).unwrap();
    let b = Checkpoint::read(&killed.join("checkpoint.bin")).unwrap();
    let end = a.header.clone();
    assert!(
        end.step > at && end.time >= 0.6,
        "{} {}",
        end.step,
        end.time
    );
    same_bits(&a, &b);
    golden::assert_golden("restart_end", &whole.join("checkpoint.bin"));
    // Every snapshot is there, and the last is the same file.
    let last = format!("snap_{:05}.vtp", end.snapshots - 1);
    assert_eq!(
        std::fs::read(whole.join(&last)).unwrap(),
        std::fs::read(killed.join(&last)).unwrap(),
        "{last}"
    );
    // The collection goes on from the one the killed run left: every snapshot, each
    // at its time, as in the run that was never stopped.
    assert_eq!(
        std::fs::read_to_string(whole.join("snapshots.pvd")).unwrap(),
        std::fs::read_to_string(killed.join("snapshots.pvd")).unwrap()
    );
    let log = std::fs::read_to_string(killed.join("run.log")).unwrap();
    assert!(
        log.contains(&format!("restart from the checkpoint at step {at}")),
        "{log}"
    );
}

/// Asserts two checkpoints hold the same state to the bit (all but the wall time each
/// run took).
fn same_bits(a: &Checkpoint, b: &Checkpoint) {
    let bits = |c: &Checkpoint| -> Vec<Vec<u8>> {
        vec![
            bytemuck::cast_slice(&c.particles.pos).to_vec(),
            bytemuck::cast_slice(&c.particles.vel).to_vec(),
            bytemuck::cast_slice(&c.particles.vel_prev).to_vec(),
            bytemuck::cast_slice(&c.particles.rho).to_vec(),
            bytemuck::cast_slice(&c.particles.rho_prev).to_vec(),
            bytemuck::cast_slice(&c.particles.press).to_vec(),
            bytemuck::cast_slice(&c.particles.kind).to_vec(),
            bytemuck::cast_slice(&c.particles.id).to_vec(),
        ]
    };
    let names = [
        "pos", "vel", "vel_prev", "rho", "rho_prev", "press", "kind", "id",
    ];
    for ((x, y), name) in bits(a).iter().zip(bits(b)).zip(names) {
        assert!(*x == y, "column {name} differs from the whole run's");
    }
    let (mut ha, mut hb) = (a.header.clone(), b.header.clone());
    assert!(ha.wall_s > 0.0 && hb.wall_s > 0.0);
    (ha.wall_s, hb.wall_s) = (0.0, 0.0);
    assert_eq!(ha.time.to_bits(), hb.time.to_bits());
    assert_eq!(ha, hb, "clock, counters, exclusions or gauges differ");
}

/// On the GPU the restarted run ends within the parity bound of the whole one.
#[test]
fn a_gpu_run_restarts_within_the_parity_bound() {
    let dir = Scratch::new("restart", "gpu");
    if !gpu_or_skip(SCENE, "a_gpu_run_restarts_within_the_parity_bound") {
        return;
    }
    let (whole, part) = (dir.path().join("whole"), dir.path().join("part"));
    let gpu = ["--dp=0.01", "--backend=gpu"];
    let run = |out: &Path, end: &str, restart: bool| {
        let mut args = vec!["run", SCENE, end];
        args.extend(gpu);
        args.extend([if restart { "--restart" } else { "--out" }, p(out)]);
        sluice_ok(&args);
    };
    run(&whole, "--end-time=0.1", false);
    run(&part, "--end-time=0.05", false);
    run(&part, "--end-time=0.1", true);
    let a = Checkpoint::read(&whole.join("checkpoint.bin")).unwrap();
    let b = Checkpoint::read(&part.join("checkpoint.bin")).unwrap();
    assert_eq!(a.header.step, b.header.step);
    assert_eq!(
        a.particles.id, b.particles.id,
        "same particles in the same order"
    );
    let gap = a
        .particles
        .pos
        .iter()
        .zip(&b.particles.pos)
        .map(|(x, y)| (*x - *y).length())
        .fold(0.0f32, f32::max);
    assert!(gap < 1e-5, "positions differ by {gap} m");
    let rho = a
        .particles
        .rho
        .iter()
        .zip(&b.particles.rho)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max);
    assert!(rho < 0.01, "densities differ by {rho}");
}

#[test]
fn a_restart_refuses_another_scene_a_missing_and_a_broken_checkpoint() {
    let dir = Scratch::new("restart", "refusals");
    let run = dir.path().join("run");
    sluice_ok(&[
        "run",
        SCENE,
        "--dp=0.02",
        "--end-time=0.02",
        "--out",
        p(&run),
    ]);

    let refused = |args: &[&str], words: &[&str]| {
        let out = sluice(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        for w in words {
            assert!(stderr.contains(w), "{args:?}: expected {w:?} in {stderr}");
        }
    };
    refused(
        &["run", SCENE, "--dp=0.01", "--restart", p(&run)],
        &["another scene", "Dp(0.02)", "Dp(0.01)"],
    );
    refused(
        &["run", SCENE, "--restart", p(dir.path())],
        &["no checkpoint.bin"],
    );
    let file = run.join("checkpoint.bin");
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() / 2]).unwrap();
    refused(
        &["run", SCENE, "--dp=0.02", "--restart", p(&run)],
        &["checkpoint.bin"],
    );
    dir.write("run/checkpoint.bin", "not a checkpoint at all");
    refused(
        &["run", SCENE, "--dp=0.02", "--restart", p(&run)],
        &["not a Sluice checkpoint"],
    );
}

/// A checkpoint records the lane width of the loops that wrote it; a restart at another
/// width goes on and says that its sums now add in another order; at the same width it
/// says nothing.
#[test]
fn a_restart_at_another_lane_width_says_so() {
    let Some(wide) = Lanes::on_this_cpu()
        .into_iter()
        .find(|&l| l != Lanes::Scalar)
    else {
        println!("SKIPPED a_restart_at_another_lane_width_says_so: no vector lanes here");
        return;
    };
    let dir = Scratch::new("restart", "lanes");
    let run = dir.path().join("run");
    let lanes_of = || {
        Checkpoint::read(&run.join("checkpoint.bin"))
            .unwrap()
            .header
            .lanes
    };
    sluice_ok(&[
        "run",
        SCENE,
        "--dp=0.02",
        "--end-time=0.02",
        "--simd=scalar",
        "--out",
        p(&run),
    ]);
    assert_eq!(lanes_of(), Some(Lanes::Scalar));
    let restart = |end: &str| {
        let simd = format!("--simd={wide}");
        let out = sluice(&["run", SCENE, "--dp=0.02", end, &simd, "--restart", p(&run)]);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{stderr}");
        stderr
    };
    let said = restart("--end-time=0.03");
    assert!(
        said.contains("written with scalar lanes")
            && said.contains(&format!("goes on with {wide}")),
        "{said}"
    );
    assert_eq!(lanes_of(), Some(wide));
    let said = restart("--end-time=0.04");
    assert!(!said.contains("lanes"), "{said}");
}
