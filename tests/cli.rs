//! The command line end to end: `sluice plan` lists the assembled pipeline, `sluice run`
//! writes its snapshots and run log and prints its summary (text or JSON).

use std::path::{Path, PathBuf};
use std::process::Output;

mod launch;
mod scratch;
#[path = "common/tiny.rs"]
mod tiny;

use launch::sluice_in;
use scratch::Scratch;
use tiny::{Tiny, edited};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Runs the binary in `cwd`; fails the test unless it exits 0. Returns (stdout, stderr).
fn sluice_ok(cwd: &Path, args: &[&std::ffi::OsStr]) -> (String, String) {
    let out: Output = sluice_in(cwd, args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "sluice {args:?} failed ({:?}):\nstdout:\n{stdout}\nstderr:\n{stderr}",
        out.status
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    (stdout, stderr)
}

/// One system row of `sluice plan`.
#[derive(Debug)]
struct Row {
    number: usize,
    name: String,
    category: String,
    backend: String,
    when: String,
    reads: Vec<String>,
    writes: Vec<String>,
}

/// The plan's fluid count and its rows, cut by the header's column positions (the
/// bodies' lines and the memory, GPU and disk estimates left out).
fn parse_plan(stdout: &str) -> (usize, Vec<Row>) {
    let mut lines = stdout.lines().filter(|l| {
        !["body ", "memory: ", "gpu: ", "disk: "]
            .iter()
            .any(|p| l.starts_with(p))
    });
    let first = lines.next().expect("a scene line");
    let fluid = first
        .split(": ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no fluid count in {first:?}"));
    assert!(first.contains(" fluid + "), "{first:?}");
    let header = lines.next().expect("a header line");
    let col = |name: &str| {
        header
            .find(name)
            .unwrap_or_else(|| panic!("no {name:?} in the header {header:?}"))
    };
    let starts = [
        0,
        col("system"),
        col("cat"),
        col("backend"),
        col("when"),
        col("reads"),
        col("writes"),
    ];
    let list = |s: &str| -> Vec<String> {
        s.split(',')
            .filter(|f| !f.is_empty())
            .map(str::to_owned)
            .collect()
    };
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let cell = |i: usize| -> String {
                let end = starts.get(i + 1).copied().unwrap_or(l.len()).min(l.len());
                l.get(starts[i]..end)
                    .unwrap_or_else(|| panic!("row {l:?} is shorter than the header"))
                    .trim()
                    .to_owned()
            };
            Row {
                number: cell(0).parse().unwrap_or_else(|_| panic!("row {l:?}")),
                name: cell(1),
                category: cell(2),
                backend: cell(3),
                when: cell(4),
                reads: list(&cell(5)),
                writes: list(&cell(6)),
            }
        })
        .collect();
    (fluid, rows)
}

fn plan_of(cwd: &Path, scene: &Path) -> (usize, Vec<Row>) {
    let (stdout, _) = sluice_ok(cwd, &["plan".as_ref(), scene.as_os_str()]);
    parse_plan(&stdout)
}

/// `sluice plan` of the tiny scene with `edits` (`tiny::edited`), in a scratch folder
/// named after `test`: its stdout and rows.
fn plan_of_tiny(test: &str, edits: &str) -> (String, Vec<Row>) {
    let dir = Scratch::new("cli", test);
    let scene = dir.write("scene.ron", &edited(edits));
    let (stdout, _) = sluice_ok(dir.path(), &["plan".as_ref(), scene.as_os_str()]);
    let (_, rows) = parse_plan(&stdout);
    (stdout, rows)
}

fn names(rows: &[Row]) -> Vec<&str> {
    rows.iter().map(|r| r.name.as_str()).collect()
}

#[test]
fn plan_of_the_dam_break_lists_its_bodies_with_their_particles_and_faces() {
    let args = ["plan".as_ref(), "scenes/dam_break_2d.ron".as_ref()];
    let (stdout, _) = sluice_ok(Path::new(ROOT), &args);
    let bodies: Vec<&str> = stdout.lines().filter(|l| l.starts_with("body ")).collect();
    assert_eq!(bodies.len(), 2, "{stdout}");
    assert!(bodies[0].starts_with("body 0 (Tank)"), "{stdout}");
    assert!(bodies[0].ends_with(", 3 wall faces"), "{stdout}");
    assert!(bodies[1].starts_with("body 1 (Fluid)"), "{stdout}");
    assert!(bodies[1].ends_with(", 0 wall faces"), "{stdout}");
    let particles = |l: &str| -> usize {
        let before = l.split(" particles").next().unwrap();
        before.rsplit(' ').next().unwrap().parse().unwrap()
    };
    let first = stdout.lines().next().unwrap();
    let count = |what: &str| -> usize {
        let before = first.split(what).next().unwrap();
        before.rsplit(' ').next().unwrap().parse().unwrap()
    };
    assert_eq!(
        particles(bodies[0]),
        count(" boundary particles"),
        "{stdout}"
    );
    assert_eq!(particles(bodies[1]), count(" fluid + "), "{stdout}");
}

/// A reader that has gone (`sluice plan ... | head -1`) ends the command as it ends
/// `cat`, by SIGPIPE: no panic, no backtrace. The pipe's read end is closed before the
/// command starts, so its first line already meets it.
#[test]
fn plan_into_a_closed_pipe_ends_quietly() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command, Stdio};

    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    let out = Command::new(launch::BIN)
        .args(["plan", "scenes/dam_break_2d.ron"])
        .current_dir(ROOT)
        .env("RUST_BACKTRACE", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::from(writer))
        .stderr(Stdio::piped())
        .output()
        .expect("start sluice");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.is_empty(), "{stderr}");
    assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "{:?}", out.status);
}

#[test]
fn plan_of_the_dam_break_lists_every_system_in_order() {
    let (fluid, rows) = plan_of(Path::new(ROOT), Path::new("scenes/dam_break_2d.ron"));
    assert!(fluid > 0);
    let expected = [
        ("bin", "NL"),
        ("sort", "NL"),
        ("reorder", "NL"),
        ("tabulate", "NL"),
        ("filter", "PI"),
        ("interact", "PI"),
        ("confine", "PI"),
        ("reduce", "SU"),
        ("integrate", "SU"),
        ("exclude", "SU"),
    ];
    let got: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r.name.as_str(), r.category.as_str()))
        .collect();
    assert_eq!(got, expected, "{rows:#?}");
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.number, i + 1, "{row:?}");
        assert_eq!(row.backend, "cpu", "{row:?}");
        assert!(!row.writes.is_empty(), "{row:?}");
        let want = if row.name == "filter" {
            "every 30 steps"
        } else {
            "every step"
        };
        assert_eq!(row.when, want, "{row:?}");
    }
    // With XSPH on (the default) the interaction writes the XSPH velocity.
    let interact = rows.iter().find(|r| r.name == "interact").unwrap();
    assert!(
        interact.writes.iter().any(|f| f == "vel_move"),
        "{interact:?}"
    );
}

#[test]
fn plan_without_shepard_or_xsph_has_no_filter_and_no_vel_move() {
    let (_, rows) = plan_of_tiny(
        "plan_no_filter",
        "physics = (shepard_every: None, xsph: None)",
    );
    let names = names(&rows);
    assert!(!names.contains(&"filter"), "{names:?}");
    assert!(names.contains(&"confine"), "{names:?}");
    let interact = rows
        .iter()
        .find(|r| r.name == "interact")
        .expect("an interact row");
    assert!(
        !interact.writes.iter().any(|f| f == "vel_move"),
        "{interact:?}"
    );
    // Nothing else touches the XSPH column either.
    for row in &rows {
        assert!(
            !row.reads.iter().chain(&row.writes).any(|f| f == "vel_move"),
            "{row:?}"
        );
    }
}

#[test]
fn plan_without_a_boundary_body_has_no_confine() {
    let (stdout, rows) = plan_of_tiny(
        "plan_no_confine",
        "physics = (gravity: Some([0.0, 0.0]), sound_speed: Some(10.0)); \
         bodies = [Fluid(min: [0.0, 0.0], max: [0.2, 0.2])]",
    );
    assert!(stdout.contains(" + 0 boundary particles"), "{stdout}");
    assert_eq!(
        names(&rows),
        [
            "bin",
            "sort",
            "reorder",
            "tabulate",
            "filter",
            "interact",
            "reduce",
            "integrate",
            "exclude"
        ]
    );
}

/// `sluice run` of the tiny scene, written in `dir`, into `dir/out` with `extra`
/// options: the scene's path, the output folder and stdout.
fn run_tiny(dir: &Scratch, extra: &[&str]) -> (PathBuf, PathBuf, String) {
    let scene = dir.write("scene.ron", &Tiny::default().text());
    let out = dir.path().join("out");
    let mut args: Vec<&std::ffi::OsStr> = vec![
        "run".as_ref(),
        scene.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ];
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    let (stdout, _) = sluice_ok(dir.path(), &args);
    (scene, out, stdout)
}

#[test]
fn run_writes_snapshots_and_a_run_log() {
    let dir = Scratch::new("cli", "run_output");
    let (_, out, stdout) = run_tiny(&dir, &[]);
    assert!(stdout.contains("PIPS"), "{stdout}");
    assert!(stdout.contains("steps/s"), "{stdout}");
    assert!(stdout.contains("run summary: tiny (2D)"), "{stdout}");

    let mut snapshots = Vec::new();
    let mut log = false;
    let mut checkpoint = false;
    let mut collection = false;
    for entry in std::fs::read_dir(&out).expect("the output folder") {
        let entry = entry.unwrap();
        assert!(entry.file_type().unwrap().is_file(), "{entry:?}");
        let name = entry.file_name().into_string().unwrap();
        if name == "run.log" {
            log = true;
        } else if name == "checkpoint.bin" {
            checkpoint = true;
        } else if name == "snapshots.pvd" {
            collection = true;
        } else if name == "run.lock" {
            // The folder's lock, left for the next run to take (removing it would race
            // with one waiting on it).
        } else if let Some(n) = name
            .strip_prefix("snap_")
            .and_then(|s| s.strip_suffix(".vtp"))
            .filter(|n| n.len() == 5 && n.bytes().all(|b| b.is_ascii_digit()))
        {
            snapshots.push(n.parse::<usize>().unwrap());
            let bytes = std::fs::read(entry.path()).unwrap();
            assert!(
                bytes.starts_with(b"<VTKFile type=\"PolyData\""),
                "{name} is not an XML poly-data file"
            );
        } else {
            panic!("unexpected file {name:?} in the output folder (a leftover temporary?)");
        }
    }
    assert!(log, "no run.log");
    assert!(checkpoint, "no checkpoint.bin");
    snapshots.sort_unstable();
    // t = 0, 0.005 and 0.01 at least.
    assert!(snapshots.len() >= 3, "{snapshots:?}");
    assert_eq!(snapshots, (0..snapshots.len()).collect::<Vec<_>>());
    assert!(
        stdout.contains(&format!("({} snapshots, run.log)", snapshots.len())),
        "{stdout}"
    );

    let log = std::fs::read_to_string(out.join("run.log")).unwrap();
    assert!(log.contains("snap_00000.vtp"), "{log}");
    assert!(log.contains("run summary"), "{log}");

    // ParaView's view of it: the collection lists every snapshot with the time the
    // log gives it, and each snapshot parses with every particle and its density.
    assert!(collection, "no snapshots.pvd");
    let pvd = std::fs::read_to_string(out.join("snapshots.pvd")).unwrap();
    let listed: Vec<(f64, String)> = pvd
        .lines()
        .filter(|l| l.contains("<DataSet"))
        .map(|l| {
            let attr = |name: &str| {
                let start = l.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
                l[start..start + l[start..].find('"').unwrap()].to_owned()
            };
            (attr("timestep").parse().unwrap(), attr("file"))
        })
        .collect();
    assert_eq!(listed.len(), snapshots.len(), "{pvd}");
    for (k, (time, file)) in listed.iter().enumerate() {
        assert_eq!(file, &format!("snap_{k:05}.vtp"), "{pvd}");
        let line = format!("t = {time:.6} s, step");
        assert!(
            log.lines()
                .any(|l| l.starts_with(&line) && l.contains(file.as_str())),
            "{file} at t = {time} is not in the log:\n{log}"
        );
    }
    // "  particles   F fluid + B boundary = N", and nothing leaves the tank.
    let particles: usize = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("particles"))
        .and_then(|l| l.rsplit("= ").next())
        .and_then(|n| n.trim().parse().ok())
        .expect("the summary gives the particle count");
    let vtk = vtkio::Vtk::import(out.join("snap_00001.vtp")).expect("vtkio parses the snapshot");
    let vtkio::model::DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("not poly data");
    };
    let piece = pieces
        .into_iter()
        .next()
        .unwrap()
        .into_loaded_piece_data(None)
        .unwrap();
    assert_eq!(piece.num_points(), particles);
    let density = piece
        .data
        .point
        .iter()
        .find_map(|a| match a {
            vtkio::model::Attribute::DataArray(d) if d.name == "density" => Some(&d.data),
            _ => None,
        })
        .expect("a density array");
    let vtkio::IOBuffer::F32(rho) = density else {
        panic!("density is not f32");
    };
    assert_eq!(rho.len(), particles);
    assert!(rho.iter().all(|r| (900.0..1100.0).contains(r)), "{rho:?}");
}

#[test]
fn run_json_reports_the_fluid_count_plan_reports() {
    let dir = Scratch::new("cli", "run_json");
    let (scene, _, stdout) = run_tiny(&dir, &["--json"]);
    let (fluid, _) = plan_of(dir.path(), &scene);
    assert_eq!(stdout.trim().lines().count(), 1, "one line:\n{stdout}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim())
        .unwrap_or_else(|e| panic!("not one JSON value ({e}):\n{stdout}"));
    assert!(v.is_object(), "{v}");
    assert_eq!(v["fluid"].as_u64(), Some(fluid as u64), "{v}");
    assert_eq!(v["scene"], "tiny", "{v}");
    assert!(v["steps"].as_u64().unwrap() > 0, "{v}");
    assert!(v["pips"].as_f64().unwrap() > 0.0, "{v}");
}

/// `sluice run SCENE --backend=gpu --no-output` plus `extra`: its output and stderr, or
/// `None` (after a SKIPPED line) without an adapter, unless SLUICE_REQUIRE_GPU is set.
fn run_on_gpu(scene: &Path, extra: &[&str], test: &str) -> Option<(Output, String)> {
    let mut args: Vec<&std::ffi::OsStr> = vec!["run".as_ref(), scene.as_os_str()];
    args.extend(
        ["--backend=gpu", "--no-output"]
            .iter()
            .chain(extra)
            .map(|a| std::ffi::OsStr::new(*a)),
    );
    let out = sluice_in(Path::new("."), &args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    if stderr.contains("no GPU adapter") && std::env::var_os("SLUICE_REQUIRE_GPU").is_none() {
        println!("SKIPPED {test}: {stderr}");
        return None;
    }
    Some((out, stderr))
}

/// A scene whose cell table is over the adapter's storage-binding limit (lavapipe's is
/// 128 MiB: a 3 m cube at dp 0.005 has 83 million cell keys) is refused before the run
/// with the limit named, and no panic.
#[test]
fn a_scene_too_large_for_the_gpu_names_the_limit() {
    let dir = Scratch::new("cli", "too_large");
    let scene = dir.write(
        "big.ron",
        "Scene(name: \"big\", dimension: 3,
            domain: (min: [0.0, 0.0, 0.0], max: [3.0, 3.0, 3.0]), resolution: Dp(0.005),
            bodies: [Fluid(min: [0.0, 0.0, 0.0], max: [0.05, 0.05, 0.05])],
            run: (end_time: 0.001))",
    );
    let Some((out, stderr)) =
        run_on_gpu(&scene, &[], "a_scene_too_large_for_the_gpu_names_the_limit")
    else {
        return;
    };
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("too large for the GPU adapter") && stderr.contains("limit max_"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// An all-GPU run reports the GPU time of every system from timestamp queries, and it is
/// less than the run's wall time (lavapipe has timestamps; an adapter without them, or
/// no adapter, is reported as SKIPPED).
#[test]
fn an_all_gpu_run_reports_each_systems_gpu_time() {
    let dir = Scratch::new("cli", "gpu_time");
    let scene = dir.write("scene.ron", &Tiny::default().text());
    let Some((out, stderr)) = run_on_gpu(
        &scene,
        &["--json"],
        "an_all_gpu_run_reports_each_systems_gpu_time",
    ) else {
        return;
    };
    assert!(out.status.success(), "{stderr}");
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("one JSON summary on stdout");
    let gpu = v["gpu_systems"].as_array().expect("gpu_systems");
    if gpu.is_empty() {
        println!("SKIPPED an_all_gpu_run_reports_each_systems_gpu_time: no timestamp queries");
        return;
    }
    let names: Vec<&str> = gpu.iter().map(|s| s["name"].as_str().unwrap()).collect();
    for system in [
        "bin",
        "sort",
        "reorder",
        "tabulate",
        "interact",
        "reduce",
        "integrate",
    ] {
        assert!(
            names.contains(&system),
            "no GPU time for {system}: {names:?}"
        );
    }
    let total: f64 = gpu.iter().map(|s| s["seconds"].as_f64().unwrap()).sum();
    let wall = v["wall_s"].as_f64().unwrap();
    assert!(
        total > 0.0 && total < wall,
        "GPU time {total} s, wall {wall} s"
    );
}

/// `sluice plan --ranks 4` of the dam break: four slabs along x that tile the domain on
/// cell planes, hold every particle once and balance their load (walls weigh less than
/// water) within the rebalance threshold, with a halo only on inner cuts.
#[test]
fn plan_with_ranks_shows_slabs_that_share_out_every_particle() {
    let args = [
        "plan".as_ref(),
        "scenes/dam_break_2d.ron".as_ref(),
        "--ranks".as_ref(),
        "4".as_ref(),
    ];
    let (stdout, _) = sluice_ok(Path::new(ROOT), &args);
    let total: usize = stdout
        .lines()
        .filter(|l| l.starts_with("body "))
        .map(|l| {
            let (_, rest) = l.split_once("], ").unwrap();
            rest.split(' ').next().unwrap().parse::<usize>().unwrap()
        })
        .sum();
    let header = stdout
        .lines()
        .position(|l| l.starts_with("rank "))
        .expect(&stdout);
    let rows: Vec<Vec<&str>> = stdout
        .lines()
        .skip(header + 1)
        .take(4)
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert!(
        stdout.contains("decomposition: 4 slabs along x"),
        "{stdout}"
    );
    let planes = |r: &[&str]| -> (u32, u32) {
        let (a, b) = r[1].split_once("..").unwrap();
        (a.parse().unwrap(), b.parse().unwrap())
    };
    assert_eq!(planes(&rows[0]).0, 0, "{stdout}");
    for w in rows.windows(2) {
        assert_eq!(planes(&w[0]).1, planes(&w[1]).0, "{stdout}");
    }
    let owned: Vec<usize> = rows.iter().map(|r| r[3].parse().unwrap()).collect();
    assert_eq!(owned.iter().sum::<usize>(), total, "{stdout}");
    let load: Vec<f64> = rows.iter().map(|r| r[4].parse().unwrap()).collect();
    let mean = load.iter().sum::<f64>() / 4.0;
    assert!(load.iter().all(|&l| l < 1.1 * mean), "{stdout}");
    assert!(
        load.iter().zip(&owned).all(|(&l, &n)| l <= n as f64),
        "{stdout}"
    );
    assert_eq!(rows[0][5], "0", "{stdout}");
    assert_eq!(rows[3][6], "0", "{stdout}");
    assert!(rows[1][5].parse::<usize>().unwrap() > 0, "{stdout}");
    assert!(stdout.contains("cost model: speed-up"), "{stdout}");
}
