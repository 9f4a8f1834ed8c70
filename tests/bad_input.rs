//! Broken scenes and bad command lines, run through the real binary.
//!
//! Every case must be reported as a user's mistake: exit code 2, one readable message on
//! stderr that names the file (with line:col for a parse error; the field and its value
//! for a validation error), and never a panic or a backtrace.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod launch;
mod scratch;

use launch::{BIN, sluice_in};
use scratch::Scratch;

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

/// A validation error: `<path>: `<field>` is <value>: <expected>`.
fn assert_invalid(code: i32, stderr: &str, scene: &Path, field: &str, value: &str) {
    let head = format!("{}: `{field}` is ", scene.display());
    assert_user_error(code, stderr, &[&head]);
    // The value follows ` is ` (a string value may come quoted).
    let rest = &stderr[stderr.find(&head).unwrap() + head.len()..];
    assert!(
        rest.trim_start_matches('"').starts_with(value),
        "the error should give {field}'s value {value:?}:\n{stderr}"
    );
}

/// A parse error at `needle`'s first occurrence in `text`: `<path>:<line>:<col>: `.
fn assert_parse_error_at(
    code: i32,
    stderr: &str,
    scene: &Path,
    (line, col): (usize, usize),
    message: &str,
) {
    let location = format!("{}:{line}:{col}: ", scene.display());
    assert_user_error(code, stderr, &[&location, message]);
}

/// 1-based line and column of the first occurrence of `needle` in `text`.
fn locate(text: &str, needle: &str) -> (usize, usize) {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} is not in the scene"));
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before[before.rfind('\n').map_or(0, |i| i + 1)..]
        .chars()
        .count()
        + 1;
    (line, col)
}

/// The valid base scene: 2D, a 0.2 m water square in a 0.4 m tank at dp = 0.02
/// (100 fluid + 51 boundary particles), each part replaceable.
#[derive(Clone)]
struct Tiny {
    dimension: &'static str,
    domain: &'static str,
    resolution: &'static str,
    physics: &'static str,
    bodies: &'static str,
    run: &'static str,
}

impl Default for Tiny {
    fn default() -> Tiny {
        Tiny {
            dimension: "2",
            domain: "(min: [-0.05, -0.05], max: [0.45, 0.35])",
            resolution: "Dp(0.02)",
            physics: "()",
            bodies: "[\n        Tank(min: [0.0, 0.0], max: [0.4, 0.3]),\n        \
                     Fluid(min: [0.0, 0.0], max: [0.2, 0.2]),\n    ]",
            run: "(end_time: 0.01, output_interval: 0.005)",
        }
    }
}

impl Tiny {
    fn text(&self) -> String {
        format!(
            "// A tiny scene for the error tests.\n\
             Scene(\n    \
                 name: \"tiny\",\n    \
                 dimension: {},\n    \
                 domain: {},\n    \
                 resolution: {},\n    \
                 physics: {},\n    \
                 bodies: {},\n    \
                 run: {},\n\
             )\n",
            self.dimension, self.domain, self.resolution, self.physics, self.bodies, self.run
        )
    }

    fn physics(physics: &'static str) -> String {
        Tiny {
            physics,
            ..Tiny::default()
        }
        .text()
    }
}

#[test]
fn the_base_scene_is_valid() {
    let dir = Scratch::new("bad-input", "base_scene_is_valid");
    let (code, stderr, _) = plan(&dir, &Tiny::default().text());
    assert_eq!(code, 0, "the base scene must plan cleanly:\n{stderr}");
}

// ---------------------------------------------------------------- parse errors

#[test]
fn malformed_ron_unclosed_paren() {
    let dir = Scratch::new("bad-input", "unclosed_paren");
    // The scene's closing `)` is missing: the file ends after `run: (...),`.
    let full = Tiny::default().text();
    let text = full.trim_end().strip_suffix(')').unwrap().to_owned();
    let last = text.trim_end();
    let line = last.matches('\n').count() + 1;
    let col = last[last.rfind('\n').unwrap() + 1..].chars().count() + 1;
    let (code, stderr, scene) = plan(&dir, &text);
    assert_parse_error_at(code, &stderr, &scene, (line, col), "end of RON");
}

#[test]
fn malformed_ron_unclosed_paren_inside_a_body() {
    let dir = Scratch::new("bad-input", "unclosed_paren_body");
    let text = Tiny::default().text().replace(
        "Fluid(min: [0.0, 0.0], max: [0.2, 0.2]),",
        "Fluid(min: [0.0, 0.0], max: [0.2, 0.2],",
    );
    let (code, stderr, scene) = plan(&dir, &text);
    // The parser notices at the `]` that closes the body list.
    let (line, _) = locate(&text, "    ],");
    assert_user_error(code, &stderr, &[&format!("{}:{line}:", scene.display())]);
}

#[test]
fn unknown_field_misspelt_end_time() {
    let dir = Scratch::new("bad-input", "unknown_field");
    let text = Tiny {
        run: "(end_tim: 0.01, output_interval: 0.005)",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_parse_error_at(code, &stderr, &scene, locate(&text, "end_tim"), "`end_tim`");
    assert!(stderr.contains("`end_time`"), "no suggestion:\n{stderr}");
}

#[test]
fn unknown_physics_field() {
    let dir = Scratch::new("bad-input", "unknown_physics_field");
    let text = Tiny::physics("(shepard: Some(30))");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_parse_error_at(code, &stderr, &scene, locate(&text, "shepard"), "`shepard`");
}

#[test]
fn wrong_type_string_for_float() {
    let dir = Scratch::new("bad-input", "wrong_type");
    // No space after the colon: ron locates a value error where the value begins,
    // counting the whitespace before it.
    let text = Tiny {
        run: "(end_time:\"soon\", output_interval: 0.005)",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_parse_error_at(
        code,
        &stderr,
        &scene,
        locate(&text, "\"soon\""),
        "Expected float",
    );
}

#[test]
fn missing_required_field() {
    let dir = Scratch::new("bad-input", "missing_field");
    let text = Tiny::default()
        .text()
        .replace("    resolution: Dp(0.02),\n", "");
    let (code, stderr, scene) = plan(&dir, &text);
    // Reported at the `)` that closes the scene, where the field was still missing.
    let line = locate(&text, "\n)\n").0 + 1;
    assert_parse_error_at(code, &stderr, &scene, (line, 1), "`resolution`");
    assert!(stderr.contains("missing"), "{stderr}");
}

#[test]
fn unknown_resolution_variant() {
    let dir = Scratch::new("bad-input", "unknown_variant");
    let text = Tiny {
        resolution: "Spacing(0.02)",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_parse_error_at(code, &stderr, &scene, locate(&text, "Spacing"), "`Spacing`");
}

#[test]
fn unknown_body_kind() {
    let dir = Scratch::new("bad-input", "unknown_body");
    let text = Tiny::default().text().replace("Tank(", "Sphere(");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_parse_error_at(code, &stderr, &scene, locate(&text, "Sphere"), "`Sphere`");
}

#[test]
fn empty_file() {
    let dir = Scratch::new("bad-input", "empty_file");
    let (code, stderr, scene) = plan(&dir, "");
    assert_parse_error_at(code, &stderr, &scene, (1, 1), "Scene");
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

#[test]
fn dp_zero() {
    let dir = Scratch::new("bad-input", "dp_zero");
    let text = Tiny {
        resolution: "Dp(0.0)",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "resolution.Dp", "0.0");
}

#[test]
fn dp_negative() {
    let dir = Scratch::new("bad-input", "dp_negative");
    // -0.5 is exact in f32 (the message widens the f32 to f64 before printing it).
    let text = Tiny {
        resolution: "Dp(-0.5)",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "resolution.Dp", "-0.5");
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
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("--dp") && stderr.contains("abc"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn dp_too_small_for_the_lattice() {
    let dir = Scratch::new("bad-input", "dp_too_small");
    let (code, stderr, scene) =
        run_scene(&dir, "plan", &Tiny::default().text(), &["--dp", "0.000001"]);
    assert_invalid(code, &stderr, &scene, "resolution", "1e-6");
    assert!(stderr.contains("too small"), "{stderr}");
}

#[test]
fn particles_zero() {
    let dir = Scratch::new("bad-input", "particles_zero");
    let text = Tiny {
        resolution: "Particles(0)",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "resolution.Particles", "0");
}

#[test]
fn fluid_body_outside_the_domain() {
    let dir = Scratch::new("bad-input", "fluid_outside");
    let text = Tiny::default().text().replace(
        "Fluid(min: [0.0, 0.0], max: [0.2, 0.2])",
        "Fluid(min: [0.0, 0.0], max: [0.2, 0.5])",
    );
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(
        code,
        &stderr,
        &scene,
        "bodies[1] (Fluid)",
        "([0.0, 0.0], [0.2, 0.5])",
    );
    assert!(stderr.contains("inside the domain"), "{stderr}");
}

#[test]
fn body_with_max_below_min() {
    let dir = Scratch::new("bad-input", "body_max_below_min");
    let text = Tiny::default().text().replace(
        "Fluid(min: [0.0, 0.0], max: [0.2, 0.2])",
        "Fluid(min: [0.2, 0.0], max: [0.1, 0.2])",
    );
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "bodies[1] (Fluid).max", "[0.1, 0.2]");
}

#[test]
fn fluid_body_thinner_than_dp_yields_no_particles() {
    let dir = Scratch::new("bad-input", "no_particles");
    // x in [0.005, 0.015]: no multiple of dp = 0.02 lies in it.
    let text = Tiny::default().text().replace(
        "Fluid(min: [0.0, 0.0], max: [0.2, 0.2])",
        "Fluid(min: [0.005, 0.005], max: [0.015, 0.2])",
    );
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(
        code,
        &stderr,
        &scene,
        "bodies[1] (Fluid)",
        "([0.005, 0.005], [0.015, 0.2])",
    );
    assert!(stderr.contains("yields none"), "{stderr}");
}

#[test]
fn tank_with_zero_layers() {
    let dir = Scratch::new("bad-input", "tank_zero_layers");
    let text = Tiny::default().text().replace(
        "Tank(min: [0.0, 0.0], max: [0.4, 0.3])",
        "Tank(min: [0.0, 0.0], max: [0.4, 0.3], layers: 0)",
    );
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "bodies[0] (Tank).layers", "0");
}

#[test]
fn tank_layers_reaching_past_the_domain() {
    let dir = Scratch::new("bad-input", "tank_layers_past_domain");
    // Four layers outwards at dp = 0.02 reach x = -0.06, past the domain's -0.05.
    let text = Tiny::default().text().replace(
        "Tank(min: [0.0, 0.0], max: [0.4, 0.3])",
        "Tank(min: [0.0, 0.0], max: [0.4, 0.3], layers: 4)",
    );
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "bodies[0] (Tank).layers", "4");
}

#[test]
fn no_fluid_body() {
    let dir = Scratch::new("bad-input", "no_fluid_body");
    let text = Tiny {
        bodies: "[Tank(min: [0.0, 0.0], max: [0.4, 0.3])]",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "bodies", "no Fluid body");
}

#[test]
fn no_bodies_at_all() {
    let dir = Scratch::new("bad-input", "no_bodies");
    let text = Tiny {
        bodies: "[]",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "bodies", "[]");
}

#[test]
fn domain_smaller_than_one_cell() {
    let dir = Scratch::new("bad-input", "domain_one_cell");
    // 2h = 2 sqrt(2) dp = 0.0566 m; the domain is 0.05 m wide.
    let text = Tiny {
        domain: "(min: [0.0, 0.0], max: [0.05, 0.05])",
        bodies: "[Fluid(min: [0.0, 0.0], max: [0.04, 0.04])]",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(
        code,
        &stderr,
        &scene,
        "domain",
        "([0.0, 0.0], [0.05, 0.05])",
    );
    assert!(stderr.contains("at least one cell"), "{stderr}");
}

#[test]
fn vector_with_three_components_in_2d() {
    let dir = Scratch::new("bad-input", "vector_components");
    let text = Tiny {
        domain: "(min: [-0.05, -0.05], max: [0.45, 0.35, 0.1])",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "domain.max", "[0.45, 0.35, 0.1]");
    assert!(stderr.contains("2 components"), "{stderr}");
}

#[test]
fn gravity_with_three_components_in_2d() {
    let dir = Scratch::new("bad-input", "gravity_components");
    let text = Tiny::physics("(gravity: Some([0.0, -9.81, 0.0]))");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(
        code,
        &stderr,
        &scene,
        "physics.gravity",
        "[0.0, -9.81, 0.0]",
    );
}

#[test]
fn dimension_four() {
    let dir = Scratch::new("bad-input", "dimension_four");
    let text = Tiny {
        dimension: "4",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "dimension", "4");
}

#[test]
fn cfl_above_one() {
    let dir = Scratch::new("bad-input", "cfl_above_one");
    let text = Tiny::physics("(cfl: 1.5)");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "physics.cfl", "1.5");
}

#[test]
fn cfl_not_a_number() {
    let dir = Scratch::new("bad-input", "cfl_nan");
    let text = Tiny::physics("(cfl: NaN)");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "physics.cfl", "NaN");
}

#[test]
fn rho_min_not_below_rho0() {
    let dir = Scratch::new("bad-input", "rho_min");
    let text = Tiny::physics("(rho_min: 1000.0)");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(
        code,
        &stderr,
        &scene,
        "physics.rho_min/rho_max",
        "(1000.0, 1300.0)",
    );
}

#[test]
fn shepard_every_some_zero() {
    let dir = Scratch::new("bad-input", "shepard_zero");
    let text = Tiny::physics("(shepard_every: Some(0))");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "physics.shepard_every", "Some(0)");
}

#[test]
fn xsph_above_one() {
    let dir = Scratch::new("bad-input", "xsph_above_one");
    let text = Tiny::physics("(xsph: Some(2.0))");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "physics.xsph", "2.0");
}

#[test]
fn euler_every_zero() {
    let dir = Scratch::new("bad-input", "euler_every_zero");
    let text = Tiny::physics("(euler_every: 0)");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "physics.euler_every", "0");
}

#[test]
fn zero_gravity_without_sound_speed() {
    let dir = Scratch::new("bad-input", "zero_gravity");
    let text = Tiny::physics("(gravity: Some([0.0, 0.0]))");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "physics.sound_speed", "None");
}

#[test]
fn end_time_zero_in_the_scene() {
    let dir = Scratch::new("bad-input", "end_time_zero");
    let text = Tiny {
        run: "(end_time: 0.0)",
        ..Tiny::default()
    }
    .text();
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(code, &stderr, &scene, "run.end_time", "0.0");
}

// ---------------------------------------------------------------- output folder

#[test]
fn unwritable_output_folder_below_a_regular_file() {
    let dir = Scratch::new("bad-input", "unwritable_out");
    let file = dir.write("a_file", "not a folder\n");
    let out = file.join("out");
    let (code, stderr, _) = run_scene(
        &dir,
        "run",
        &Tiny::default().text(),
        &["--out", out.to_str().unwrap()],
    );
    assert_user_error(
        code,
        &stderr,
        &[&format!(
            "{}: output folder cannot be written",
            out.display()
        )],
    );
    // Refused before any step: the progress lines never started.
    assert!(!stderr.contains("steps/s"), "{stderr}");
}

#[test]
fn output_folder_is_a_regular_file() {
    let dir = Scratch::new("bad-input", "out_is_file");
    let file = dir.write("a_file", "not a folder\n");
    let (code, stderr, _) = run_scene(
        &dir,
        "run",
        &Tiny::default().text(),
        &["--out", file.to_str().unwrap()],
    );
    assert_user_error(
        code,
        &stderr,
        &[&format!(
            "{}: output folder cannot be written",
            file.display()
        )],
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder\n");
}

#[test]
fn run_reports_scene_errors_like_plan() {
    let dir = Scratch::new("bad-input", "run_scene_error");
    let out = dir.path().join("out");
    let text = Tiny::physics("(cfl: 1.5)");
    let (code, stderr, scene) = run_scene(&dir, "run", &text, &["--out", out.to_str().unwrap()]);
    assert_invalid(code, &stderr, &scene, "physics.cfl", "1.5");
    assert!(
        !out.exists(),
        "a refused scene must not create its output folder"
    );
}

// ---------------------------------------------------------------- known bugs
//
// These document bugs found while writing this file (see the report); they fail today.
// Run them with `cargo test --release --test bad_input -- --ignored`.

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
    let (code, stderr, scene) = run_scene(&dir, "run", text, &["--no-output"]);
    assert_invalid(
        code,
        &stderr,
        &scene,
        "domain",
        "([0.0, 0.0, 0.0], [4.1943035",
    );
}

#[test]
fn tiny_h_in_2d_is_an_error_not_a_panic() {
    let dir = Scratch::new("bad-input", "tiny_h_2d");
    let text = Tiny::physics("(h: Some(1e-10))");
    let (code, stderr, scene) = plan(&dir, &text);
    assert_invalid(
        code,
        &stderr,
        &scene,
        "domain",
        "([-0.05, -0.05], [0.45, 0.35])",
    );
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
        &Tiny {
            run: "(end_time: 0.01, output_interval: 1e-20)",
            ..Tiny::default()
        }
        .text(),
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
