//! Broken scenes and bad command lines, run through the real binary.
//!
//! Every case must be reported as a user's mistake: exit code 2, one readable message on
//! stderr that names the file with the line:col of the mistake (of the field, for a
//! broken rule: then its name and value too), and never a panic or a backtrace.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod launch;
#[path = "common/locate.rs"]
mod locate;
mod scratch;
#[path = "common/tiny.rs"]
mod tiny;

use launch::{BIN, sluice_in};
use locate::locate;
use scratch::Scratch;
use tiny::{Tiny, edited};

/// Runs the binary in `cwd`: (exit code, stderr).
fn sluice(cwd: &Path, args: &[&std::ffi::OsStr]) -> (i32, String) {
    let out = sluice_in(cwd, args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let code = out
        .status
        .code()
        .unwrap_or_else(|| panic!("sluice was killed by a signal; stderr:\n{stderr}"));
    (code, stderr)
}

/// Writes `text` as `scene.ron` in the scratch folder and runs
/// `sluice <command> <scene> <extra...>`: returns (exit code, stderr) and the scene's path.
fn run_scene(dir: &Scratch, command: &str, text: &str, extra: &[&str]) -> (i32, String, PathBuf) {
    let scene = dir.write("scene.ron", text);
    let mut args: Vec<&std::ffi::OsStr> = vec![command.as_ref(), scene.as_os_str()];
    args.extend(extra.iter().map(|a| std::ffi::OsStr::new(*a)));
    let (code, stderr) = sluice(dir.path(), &args);
    (code, stderr, scene)
}

/// `sluice plan` of a scene text (parse and validation errors).
fn plan(dir: &Scratch, text: &str) -> (i32, String, PathBuf) {
    run_scene(dir, "plan", text, &[])
}

/// Exit code 2, every `expected` piece on stderr, no panic, no backtrace.
fn assert_user_error(code: i32, stderr: &str, expected: &[&str]) {
    assert!(
        !stderr.contains("panicked"),
        "sluice panicked instead of reporting an error:\n{stderr}"
    );
    assert!(
        !stderr.contains("stack backtrace") && !stderr.contains("RUST_BACKTRACE"),
        "stderr holds a backtrace:\n{stderr}"
    );
    assert_eq!(code, 2, "exit code; stderr:\n{stderr}");
    assert!(
        stderr.starts_with("error: "),
        "stderr should start with `error: `:\n{stderr}"
    );
    for piece in expected {
        assert!(stderr.contains(piece), "stderr lacks {piece:?}:\n{stderr}");
    }
}

/// `<path>:<line>:<col>`, or the path alone where the error has no place in the file.
fn place(scene: &Path, at: Option<(usize, usize)>) -> String {
    match at {
        Some((line, col)) => format!("{}:{line}:{col}", scene.display()),
        None => scene.display().to_string(),
    }
}

/// A broken rule: `<place>: `<field>` is <value>: <expected>`.
fn assert_invalid(
    (code, stderr, scene): &(i32, String, PathBuf),
    at: Option<(usize, usize)>,
    field: &str,
    value: &str,
) {
    let head = format!("{}: `{field}` is ", place(scene, at));
    assert_user_error(*code, stderr, &[&head]);
    // The value follows ` is ` (a string value may come quoted).
    let rest = &stderr[stderr.find(&head).unwrap() + head.len()..];
    assert!(
        rest.trim_start_matches('"').starts_with(value),
        "the error should give {field}'s value {value:?}:\n{stderr}"
    );
}

/// A parse error: `<path>:<line>:<col>: ` and `message` on stderr.
fn assert_parse_error_at(
    (code, stderr, scene): &(i32, String, PathBuf),
    at: (usize, usize),
    message: &str,
) {
    let location = format!("{}: ", place(scene, Some(at)));
    assert_user_error(*code, stderr, &[&location, message]);
}

/// The columns of a table's row, trimmed.
fn columns(row: &str) -> Vec<&str> {
    row.split(" | ").map(str::trim).collect()
}

/// Runs `case` on every row of `table` (its blank lines and `#` notes skipped), each in
/// a thread and a scratch folder of its own named by the row's first column, and fails
/// with the names of the rows that failed (their messages above).
fn each_row(table: &str, case: fn(&Scratch, &[&str])) {
    let failed: Vec<&str> = std::thread::scope(|scope| {
        let runs: Vec<_> = table
            .lines()
            .map(str::trim)
            .filter(|row| !row.is_empty() && !row.starts_with('#'))
            .map(|row| {
                let cols = columns(row);
                let name = cols[0];
                let run = scope.spawn(move || case(&Scratch::new("bad-input", name), &cols));
                (name, run)
            })
            .collect();
        runs.into_iter()
            .filter_map(|(name, run)| run.join().is_err().then_some(name))
            .collect()
    });
    assert!(failed.is_empty(), "failed cases: {failed:?}");
}

#[test]
fn the_base_scene_is_valid() {
    let dir = Scratch::new("bad-input", "base_scene_is_valid");
    let (code, stderr, _) = plan(&dir, &Tiny::default().text());
    assert_eq!(code, 0, "the base scene must plan cleanly:\n{stderr}");
}

// ---------------------------------------------------------------- parse errors

/// Scenes ron refuses: name | edits of the base scene (`tiny::edited`) | the text the
/// error points at (its first occurrence) | pieces the message holds, `&` between them.
const PARSE: &str = r#"
    unknown_field         | run = (end_tim: 0.01, output_interval: 0.005) | end_tim | `end_tim` & `end_time`
    unknown_physics_field | physics = (shepard: Some(30))                 | shepard | `shepard`
    # No space after the colon: ron locates a value error where the value begins,
    # counting the whitespace before it.
    wrong_type            | run = (end_time:"soon", output_interval: 0.005) | "soon" | Expected float
    unknown_variant       | resolution = Spacing(0.02)                    | Spacing | `Spacing`
    unknown_body          | Tank( ~> Sphere(                              | Sphere  | `Sphere`
"#;

#[test]
fn parse_errors_name_the_line_and_column() {
    each_row(PARSE, |dir, cols| {
        let text = edited(cols[1]);
        let pieces: Vec<&str> = cols[3].split(" & ").collect();
        let out = plan(dir, &text);
        assert_parse_error_at(&out, locate(&text, cols[2]), pieces[0]);
        assert_user_error(out.0, &out.1, &pieces);
    });
}

#[test]
fn malformed_ron_unclosed_paren() {
    let dir = Scratch::new("bad-input", "unclosed_paren");
    // The scene's closing `)` is missing: the file ends after `run: (...),`.
    let full = Tiny::default().text();
    let text = full.trim_end().strip_suffix(')').unwrap().to_owned();
    let last = text.trim_end();
    let line = last.matches('\n').count() + 1;
    let col = last[last.rfind('\n').unwrap() + 1..].chars().count() + 1;
    assert_parse_error_at(&plan(&dir, &text), (line, col), "end of RON");
}

#[test]
fn malformed_ron_unclosed_paren_inside_a_body() {
    let dir = Scratch::new("bad-input", "unclosed_paren_body");
    let text = edited("max: [0.2, 0.2]), ~> max: [0.2, 0.2],");
    let (code, stderr, scene) = plan(&dir, &text);
    // The parser notices at the `]` that closes the body list.
    let (line, _) = locate(&text, "    ],");
    assert_user_error(code, &stderr, &[&format!("{}:{line}:", scene.display())]);
}

#[test]
fn missing_required_field() {
    let dir = Scratch::new("bad-input", "missing_field");
    let text = Tiny::default()
        .text()
        .replace("    resolution: Dp(0.02),\n", "");
    let out = plan(&dir, &text);
    // Reported at the `)` that closes the scene, where the field was still missing.
    let line = locate(&text, "\n)\n").0 + 1;
    assert_parse_error_at(&out, (line, 1), "`resolution`");
    assert!(out.1.contains("missing"), "{}", out.1);
}

#[test]
fn empty_file() {
    let dir = Scratch::new("bad-input", "empty_file");
    assert_parse_error_at(&plan(&dir, ""), (1, 1), "Scene");
}

// ---------------------------------------------------------------- unreadable files

#[test]
fn missing_file() {
    let dir = Scratch::new("bad-input", "missing_file");
    let scene = dir.path().join("no_such_scene.ron");
    let (code, stderr) = sluice(dir.path(), &["plan".as_ref(), scene.as_os_str()]);
    assert_user_error(
        code,
        &stderr,
        &[
            &format!("{}: cannot read the scene", scene.display()),
            "No such file",
        ],
    );
}

#[test]
fn scene_path_is_a_folder() {
    let dir = Scratch::new("bad-input", "scene_is_folder");
    let (code, stderr) = sluice(dir.path(), &["plan".as_ref(), dir.path().as_os_str()]);
    assert_user_error(
        code,
        &stderr,
        &[&format!("{}: cannot read the scene", dir.path().display())],
    );
}

// ---------------------------------------------------------------- validation errors

/// Scenes that parse but break a rule: name | edits of the base scene | the text the
/// error points at, the field's key or element (its first occurrence) | the field |
/// its value as the error gives it | a piece the message also holds, if any.
const INVALID: &str = r#"
    dp_zero           | resolution = Dp(0.0)        | Dp(0.0)       | resolution.Dp        | 0.0
    # -0.5 is exact in f32 (the message widens the f32 to f64 before printing it).
    dp_negative       | resolution = Dp(-0.5)       | Dp(-0.5)      | resolution.Dp        | -0.5
    particles_zero    | resolution = Particles(0)   | Particles(0)  | resolution.Particles | 0
    fluid_outside     | max: [0.2, 0.2] ~> max: [0.2, 0.5] | Fluid( | bodies[1] (Fluid) | ([0.0, 0.0], [0.2, 0.5]) | inside the domain
    body_max_below_min | Fluid(min: [0.0, 0.0], max: [0.2, 0.2]) ~> Fluid(min: [0.2, 0.0], max: [0.1, 0.2]) | max: [0.1 | bodies[1] (Fluid).max | [0.1, 0.2]
    # x in [0.005, 0.015]: no multiple of dp = 0.02 lies in it.
    no_particles      | Fluid(min: [0.0, 0.0], max: [0.2, 0.2]) ~> Fluid(min: [0.005, 0.005], max: [0.015, 0.2]) | Fluid( | bodies[1] (Fluid) | ([0.005, 0.005], [0.015, 0.2]) | yields none
    tank_zero_layers  | max: [0.4, 0.3]) ~> max: [0.4, 0.3], layers: 0) | layers | bodies[0] (Tank).layers | 0
    # Four layers outwards at dp = 0.02 reach x = -0.06, past the domain's -0.05.
    tank_layers_past_domain | max: [0.4, 0.3]) ~> max: [0.4, 0.3], layers: 4) | layers | bodies[0] (Tank).layers | 4
    no_fluid_body     | bodies = [Tank(min: [0.0, 0.0], max: [0.4, 0.3])] | bodies | bodies | no Fluid body
    no_bodies         | bodies = []                 | bodies        | bodies               | []
    # 2h = 2 sqrt(2) dp = 0.0566 m; the domain is 0.05 m wide.
    domain_one_cell   | domain = (min: [0.0, 0.0], max: [0.05, 0.05]); bodies = [Fluid(min: [0.0, 0.0], max: [0.04, 0.04])] | domain | domain | ([0.0, 0.0], [0.05, 0.05]) | at least one cell
    vector_components | domain = (min: [-0.05, -0.05], max: [0.45, 0.35, 0.1]) | max: [0.45 | domain.max | [0.45, 0.35, 0.1] | 2 components
    gravity_components | physics = (gravity: Some([0.0, -9.81, 0.0])) | gravity | physics.gravity | [0.0, -9.81, 0.0]
    dimension_four    | dimension = 4               | dimension     | dimension            | 4
    cfl_above_one     | physics = (cfl: 1.5)        | cfl           | physics.cfl          | 1.5
    cfl_not_a_number  | physics = (cfl: NaN)        | cfl           | physics.cfl          | NaN
    rho_min           | physics = (rho_min: 1000.0) | rho_min       | physics.rho_min/rho_max | (1000.0, 1300.0)
    shepard_every_zero | physics = (shepard_every: Some(0)) | shepard_every | physics.shepard_every | Some(0)
    xsph_above_one    | physics = (xsph: Some(2.0)) | xsph          | physics.xsph         | 2.0
    euler_every_zero  | physics = (euler_every: 0)  | euler_every   | physics.euler_every  | 0
    no_penetration_dynamic | physics = (no_penetration: true) | no_penetration | physics.no_penetration | true | boundary: Modified
    # The field is left out: the error points at the physics that would hold it.
    zero_gravity      | physics = (gravity: Some([0.0, 0.0])) | physics: | physics.sound_speed | None
    end_time_zero     | run = (end_time: 0.0)       | end_time      | run.end_time         | 0.0
    force_on_fluid    | run = (end_time: 0.01), gauges: (forces: [(name: "f", body: 1)]) | body: 1 | gauges.forces[0].body | 1 | is a Fluid
    force_no_body     | run = (end_time: 0.01), gauges: (forces: [(name: "f", body: 5)]) | body: 5 | gauges.forces[0].body | 5 | has 2 bodies
    # Found as a bug while the error tests were first written: it once panicked.
    tiny_h_in_2d      | physics = (h: Some(1e-10))  | domain        | domain               | ([-0.05, -0.05], [0.45, 0.35])
"#;

#[test]
fn broken_rules_name_the_field_its_value_and_where_it_is() {
    each_row(INVALID, |dir, cols| {
        let text = edited(cols[1]);
        let out = plan(dir, &text);
        assert_invalid(&out, Some(locate(&text, cols[2])), cols[3], cols[4]);
        if let Some(piece) = cols.get(5) {
            assert!(out.1.contains(piece), "stderr lacks {piece:?}:\n{}", out.1);
        }
    });
}

/// Scenes whose fields pass the check but whose lattice or build fails: the error still
/// points at the field to change, as the check's do (columns as in `INVALID`).
const BUILT: &str = r#"
    # Tank and fluid span about 6e9 lattice points at this dp, over the limit of 2^31.
    lattice_too_large | resolution = Dp(0.000005) | resolution | resolution | 5e-6 | 2^31
    # rho0 g H overflows f32: the hydrostatic start is not finite.
    hydrostatic_overflow | physics = (gravity: Some([0.0, -1e38]), sound_speed: Some(10.0)) | gravity | physics.gravity | [0.0, -1e38] | hydrostatic start
"#;

#[test]
fn lattice_and_build_errors_name_the_field_and_where_it_is() {
    each_row(BUILT, |dir, cols| {
        let text = edited(cols[1]);
        let out = plan(dir, &text);
        assert_invalid(&out, Some(locate(&text, cols[2])), cols[3], cols[4]);
        assert!(
            out.1.contains(cols[5]),
            "stderr lacks {:?}:\n{}",
            cols[5],
            out.1
        );
    });
}

#[test]
fn run_reports_scene_errors_like_plan() {
    let dir = Scratch::new("bad-input", "run_scene_error");
    let out = dir.path().join("out");
    let text = edited("physics = (cfl: 1.5)");
    let refused = run_scene(&dir, "run", &text, &["--out", out.to_str().unwrap()]);
    assert_invalid(&refused, Some(locate(&text, "cfl")), "physics.cfl", "1.5");
    assert!(
        !out.exists(),
        "a refused scene must not create its output folder"
    );
}

#[test]
fn dp_zero_on_the_command_line() {
    let dir = Scratch::new("bad-input", "dp_zero_cli");
    let (code, stderr, _) = run_scene(&dir, "plan", &Tiny::default().text(), &["--dp", "0"]);
    assert_user_error(
        code,
        &stderr,
        &["--dp is 0", "expected a particle spacing > 0"],
    );
}

#[test]
fn dp_not_a_number_on_the_command_line() {
    let dir = Scratch::new("bad-input", "dp_abc_cli");
    let (code, stderr, _) = run_scene(&dir, "plan", &Tiny::default().text(), &["--dp", "abc"]);
    // clap's own usage error, also exit code 2.
    assert_user_error(code, &stderr, &["--dp", "abc"]);
}

/// A lane width that does not exist, and one this CPU lacks (where it lacks one), are
/// usage errors that say what there is.
#[test]
fn simd_unknown_or_missing_on_this_cpu() {
    let dir = Scratch::new("bad-input", "simd_cli");
    let (code, stderr, _) = run_scene(&dir, "plan", &Tiny::default().text(), &["--simd", "sse"]);
    assert_user_error(code, &stderr, &["--simd", "sse", "scalar, avx2, avx512"]);
    let missing = sluice_engine::Lanes::ALL
        .into_iter()
        .find(|l| !l.available());
    if let Some(l) = missing {
        let (code, stderr, _) =
            run_scene(&dir, "plan", &Tiny::default().text(), &["--simd", l.name()]);
        assert_user_error(code, &stderr, &["cannot run", l.name(), "it has: scalar"]);
    }
}

/// More ranks than the particles' extent has slabs of the halo's width: a usage error
/// that gives the most that fit.
#[test]
fn ranks_that_do_not_fit_the_scene() {
    let dir = Scratch::new("bad-input", "ranks");
    let (code, stderr, _) = run_scene(&dir, "plan", &Tiny::default().text(), &["--ranks", "500"]);
    assert_user_error(
        code,
        &stderr,
        &["--ranks 500", "cell planes", "the most that fit is"],
    );
    let (code, stderr, _) = run_scene(&dir, "plan", &Tiny::default().text(), &["--ranks", "0"]);
    assert_user_error(code, &stderr, &["--ranks 0", "at least one rank"]);
}

/// Under `mpirun -np 2` this single-process build refuses to start, before it makes
/// its output folder; a world of one rank runs as without the launcher.
#[test]
fn several_mpi_ranks_are_refused_before_anything_is_written() {
    let dir = Scratch::new("bad-input", "mpi_ranks");
    let scene = dir.write("scene.ron", &Tiny::default().text());
    let out = dir.path().join("out");
    let launched = |size: &str, command: &str| {
        Command::new(BIN)
            .args([
                command.as_ref(),
                scene.as_os_str(),
                "--out".as_ref(),
                out.as_os_str(),
            ])
            .current_dir(dir.path())
            .env("WGPU_BACKEND", "vulkan")
            .env("OMPI_COMM_WORLD_SIZE", size)
            .stdin(Stdio::null())
            .output()
            .expect("start sluice")
    };
    let refused = launched("2", "run");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_user_error(
        refused.status.code().unwrap(),
        &stderr,
        &[
            "one of 2 MPI ranks",
            "OMPI_COMM_WORLD_SIZE=2",
            "one output folder",
        ],
    );
    assert!(!out.exists(), "the refused run made {}", out.display());
    let alone = launched("1", "run");
    assert!(
        alone.status.success(),
        "{}",
        String::from_utf8_lossy(&alone.stderr)
    );
    assert!(out.join("run.log").exists());
}

/// The spacing is the command line's, not the file's: the error points at no line.
#[test]
fn dp_too_small_for_the_lattice() {
    let dir = Scratch::new("bad-input", "dp_too_small");
    let out = run_scene(&dir, "plan", &Tiny::default().text(), &["--dp", "0.000001"]);
    assert_invalid(&out, None, "resolution", "1e-6");
    assert!(out.1.contains("too small"), "{}", out.1);
}

// ---------------------------------------------------------------- output folder

/// `sluice run` of the base scene with `--out out`, refused: its stderr, which names
/// the folder.
fn refused_output(dir: &Scratch, out: &Path) -> String {
    let (code, stderr, _) = run_scene(
        dir,
        "run",
        &Tiny::default().text(),
        &["--out", out.to_str().unwrap()],
    );
    let says = format!("{}: output folder cannot be written", out.display());
    assert_user_error(code, &stderr, &[&says]);
    stderr
}

#[test]
fn unwritable_output_folder_below_a_regular_file() {
    let dir = Scratch::new("bad-input", "unwritable_out");
    let file = dir.write("a_file", "not a folder\n");
    let stderr = refused_output(&dir, &file.join("out"));
    // Refused before any step: the progress lines never started.
    assert!(!stderr.contains("steps/s"), "{stderr}");
}

#[test]
fn output_folder_is_a_regular_file() {
    let dir = Scratch::new("bad-input", "out_is_file");
    let file = dir.write("a_file", "not a folder\n");
    refused_output(&dir, &file);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder\n");
}

// ---------------------------------------------------------------- once bugs
//
// Found while this file was first written (they panicked or hung then).

#[test]
fn grid_cell_count_overflow_is_an_error_not_a_panic() {
    let dir = Scratch::new("bad-input", "grid_overflow");
    // Cells of side h = 1e-6 m: 2^22 x 2^22 x 2^20 cells, a product of 2^64.
    let text = "Scene(\n    name: \"wrap\",\n    dimension: 3,\n    \
                domain: (min: [0.0, 0.0, 0.0], max: [4.1943035, 4.1943035, 1.0485755]),\n    \
                resolution: Dp(0.1),\n    \
                physics: (h: Some(0.000001), sound_speed: Some(10.0)),\n    \
                bodies: [Fluid(min: [0.0, 0.0, 0.0], max: [0.2, 0.2, 0.2])],\n    \
                run: (end_time: 0.001, output_interval: 0.001),\n)\n";
    let out = run_scene(&dir, "run", text, &["--no-output"]);
    let at = locate(text, "domain");
    assert_invalid(&out, Some(at), "domain", "([0.0, 0.0, 0.0], [4.1943035");
}

#[test]
fn end_time_zero_on_the_command_line() {
    let dir = Scratch::new("bad-input", "end_time_zero_cli");
    let out = dir.path().join("out");
    let (code, stderr, _) = run_scene(
        &dir,
        "run",
        &Tiny::default().text(),
        &["--out", out.to_str().unwrap(), "--end-time", "0"],
    );
    assert_user_error(code, &stderr, &["--end-time"]);
}

#[test]
fn tiny_output_interval_terminates() {
    let dir = Scratch::new("bad-input", "tiny_interval");
    let scene = dir.write(
        "scene.ron",
        &edited("run = (end_time: 0.01, output_interval: 1e-20)"),
    );
    let out = dir.path().join("out");
    let log = std::fs::File::create(dir.path().join("stderr.txt")).unwrap();
    let mut child = Command::new(BIN)
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .current_dir(dir.path())
        .env("WGPU_BACKEND", "vulkan")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .expect("start sluice");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if start.elapsed() > Duration::from_secs(30) {
            child.kill().unwrap();
            child.wait().unwrap();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stderr = std::fs::read_to_string(dir.path().join("stderr.txt")).unwrap();
    let status = status.unwrap_or_else(|| panic!("still running after 30 s:\n{stderr}"));
    // Either refused (2) or run with a snapshot per step (0); never a hang or a panic.
    assert!(
        matches!(status.code(), Some(0 | 2)),
        "{status:?}:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}
