//! `sluice stress`, the stability suite of `scenes/stress/suite.ron`, end to end: the CI
//! size turns out as its manifest says on the CPU (and a subset on the GPU), the report
//! it writes agrees with itself, an outcome other than the expected one fails the
//! command, and a broken manifest or scene field is a user's error naming the field.

use std::path::{Path, PathBuf};
use std::process::Output;

mod launch;
#[path = "common/locate.rs"]
mod locate;
mod scratch;

use launch::sluice_in;
use locate::locate;
use scratch::Scratch;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn manifest() -> PathBuf {
    Path::new(ROOT).join("scenes/stress/suite.ron")
}

fn text(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `sluice stress --manifest M --out DIR extra...`: the output and the parsed report.
fn stress(dir: &Scratch, manifest: &Path, extra: &[&str]) -> (Output, Option<serde_json::Value>) {
    let out_dir = dir.path().join("out");
    let mut args: Vec<&std::ffi::OsStr> = vec![
        "stress".as_ref(),
        "--manifest".as_ref(),
        manifest.as_os_str(),
        "--out".as_ref(),
        out_dir.as_os_str(),
    ];
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    let out = sluice_in(dir.path(), &args);
    let report = std::fs::read_to_string(out_dir.join("report.json"))
        .ok()
        .map(|t| serde_json::from_str(&t).expect("report.json is JSON"));
    (out, report)
}

/// The names of the manifest's cases, in order, read from its text (`(name: "..."`),
/// independently of the command's own parser.
fn case_names(manifest: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(manifest).unwrap();
    text.split("(name: \"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().to_owned())
        .collect()
}

/// Every case in the report is as its manifest expects, and the report agrees with
/// itself: the outcome with the expectation, the energy series with the figures of the
/// table, the files a failed run wrote with the count the run made.
fn assert_report(report: &serde_json::Value, out_dir: &Path, names: &[String]) {
    let cases = report["cases"].as_array().expect("cases");
    let got: Vec<&str> = cases.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(got, names, "the report's cases are not the manifest's");
    for c in cases {
        let name = c["name"].as_str().unwrap();
        assert!(
            c["as_expected"].as_bool().unwrap(),
            "{name} is not as expected: {}",
            c["differences"]
        );
        let survived = c["survived"].as_bool().unwrap();
        match c["expected"].as_str().unwrap() {
            "survive" => {
                assert!(survived, "{name}: {}", c["error"]);
                let (t, end) = (
                    c["simulated_s"].as_f64().unwrap(),
                    c["end_time"].as_f64().unwrap(),
                );
                assert!(
                    t >= end,
                    "{name} survived but stopped at t = {t} of {end} s"
                );
            }
            "fail" => {
                assert!(!survived, "{name} survived");
                let e = c["error"].as_str().unwrap();
                assert!(
                    e.starts_with("step "),
                    "{name}: a diagnosis names its step: {e}"
                );
            }
            other => panic!("{name}: expected {other:?}"),
        }
        for b in c["bounds"].as_array().unwrap() {
            assert!(b["ok"].as_bool().unwrap(), "{name}: {b}");
        }
        if let Some(w) = c["written"].as_object() {
            assert!(w["problem"].is_null(), "{name}: {}", w["problem"]);
            assert!(w["snapshots"].as_u64().unwrap() > 0, "{name} wrote nothing");
            let folder = out_dir.join(name);
            let snaps = std::fs::read_dir(&folder)
                .unwrap()
                .filter(|e| {
                    let n = e.as_ref().unwrap().file_name();
                    n.to_string_lossy().ends_with(".vtp")
                })
                .count();
            assert_eq!(snaps as u64, w["snapshots"].as_u64().unwrap(), "{name}");
        }
        // The energy series: its first row and largest total are the table's figures,
        // its largest density variation the case's metric.
        let csv = std::fs::read_to_string(out_dir.join(name).join("energy.csv"))
            .unwrap_or_else(|e| panic!("{name}: energy.csv: {e}"));
        let rows: Vec<Vec<f64>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert!(rows.len() >= 2, "{name}: {} samples", rows.len());
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-30);
        assert!(
            close(rows[0][3], c["energy_first"].as_f64().unwrap()),
            "{name}"
        );
        let max_e = rows.iter().map(|r| r[3]).fold(f64::MIN, f64::max);
        assert!(close(max_e, c["energy_max"].as_f64().unwrap()), "{name}");
        let max_rho = rows.iter().map(|r| r[4]).fold(f64::MIN, f64::max);
        let metric = c["metrics"]["DensityVariation"].as_f64().unwrap();
        assert!(close(max_rho, metric), "{name}: {max_rho} vs {metric}");
        assert!(
            rows.windows(2).all(|w| w[1][0] > w[0][0]),
            "{name}: sample times do not increase"
        );
    }
    for check in report["checks"].as_array().unwrap() {
        assert_eq!(check["as_expected"], true, "{check}");
    }
    assert_eq!(report["all_as_expected"], true);
}

#[test]
fn the_ci_suite_turns_out_as_its_manifest_expects() {
    let dir = Scratch::new("stress", "ci");
    let (out, report) = stress(&dir, &manifest(), &[]);
    let (stdout, stderr) = text(&out);
    assert!(
        out.status.success(),
        "sluice stress failed ({:?}):\n{stdout}\n{stderr}",
        out.status
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    let report = report.expect("report.json");
    let names = case_names(&manifest());
    assert!(names.len() >= 10, "{names:?}");
    assert_report(&report, &dir.path().join("out"), &names);
    for name in &names {
        assert!(
            stdout.contains(name.as_str()),
            "{name} is not in the table:\n{stdout}"
        );
    }
    let md = std::fs::read_to_string(dir.path().join("out/report.md")).unwrap();
    assert_eq!(
        md.lines().filter(|l| l.starts_with("| ")).count(),
        names.len() + 1,
        "one table row per case and a header:\n{md}"
    );
}

/// The cases that diagnose (an injected NaN, the clamp limit, the exclusion limit) on an
/// all-GPU pipeline, against the same cases on the CPU: the same outcome, and for the
/// injections the same diagnosis (step, particle, field). SKIPPED without an adapter,
/// unless SLUICE_REQUIRE_GPU is set.
#[test]
fn the_diagnosing_cases_turn_out_alike_on_the_gpu() {
    // In the manifest's order, which the report keeps.
    let only = "spill_limit,nan_velocity,nan_density,nan_position,clamp_limit";
    let gpu_dir = Scratch::new("stress", "gpu");
    let (out, report) = stress(&gpu_dir, &manifest(), &["--backend", "gpu", "--only", only]);
    let (stdout, stderr) = text(&out);
    if stderr.contains("no GPU adapter") && std::env::var_os("SLUICE_REQUIRE_GPU").is_none() {
        println!("SKIPPED the_diagnosing_cases_turn_out_alike_on_the_gpu: {stderr}");
        return;
    }
    assert!(out.status.success(), "{stdout}\n{stderr}");
    let gpu = report.expect("report.json");
    assert_eq!(gpu["backend"], "gpu");
    let names: Vec<String> = only.split(',').map(str::to_owned).collect();
    assert_report(&gpu, &gpu_dir.path().join("out"), &names);

    let cpu_dir = Scratch::new("stress", "gpu_twin");
    let (out, cpu) = stress(&cpu_dir, &manifest(), &["--backend", "cpu", "--only", only]);
    assert!(out.status.success(), "{:?}", text(&out));
    let cpu = cpu.expect("report.json");
    for (a, b) in cpu["cases"]
        .as_array()
        .unwrap()
        .iter()
        .zip(gpu["cases"].as_array().unwrap())
    {
        let name = a["name"].as_str().unwrap();
        assert_eq!(a["survived"], b["survived"], "{name}");
        assert_eq!(a["excluded"], b["excluded"], "{name}");
        if name.starts_with("nan_") && !a["error"].is_null() {
            assert_eq!(diagnosis(&a["error"]), diagnosis(&b["error"]), "{name}");
        }
    }
}

/// The step, particle and field a non-finite diagnosis names ("step N, t = T s: fluid
/// particle I has F = V"), leaving out the time and value, which rounding moves.
fn diagnosis(error: &serde_json::Value) -> (String, String, String) {
    let e = error.as_str().expect("an error");
    let after = |key: &str, end: char| {
        let rest = &e[e.find(key).unwrap_or_else(|| panic!("no {key:?} in {e}")) + key.len()..];
        rest[..rest.find(end).unwrap_or(rest.len())].to_owned()
    };
    (
        after("step ", ','),
        after("particle ", ' '),
        after(" has ", ' '),
    )
}

/// A manifest whose expectations are wrong must fail the command (exit 1) and say which
/// case and why: an injected NaN expected to be survived, a bound no run can meet, and a
/// dt scaling held to a tolerance no run meets.
#[test]
fn an_outcome_other_than_expected_fails_the_suite() {
    let dir = Scratch::new("stress", "unexpected");
    let scenes = Path::new(ROOT).join("scenes/stress");
    let nan = scenes.join("nan.ron");
    let c20 = scenes.join("dam_break_c20.ron");
    let c40 = scenes.join("dam_break_c40.ron");
    let manifest = dir.write(
        "suite.ron",
        &format!(
            "Suite(cases: [
                (name: \"nan\", scene: {nan:?}, about: \"a NaN expected to be survived\",
                 inject: Some((step: 20, particle: Fluid(3), field: Velocity)),
                 expect: Survive()),
                (name: \"a\", scene: {c20:?}, about: \"an impossible bound\",
                 ci: (dp: Some(0.04), end_time: Some(0.05)),
                 expect: Survive(bounds: [(metric: DensityVariation, max: Some(0.0))])),
                (name: \"b\", scene: {c40:?}, about: \"the scaling's other case\",
                 ci: (dp: Some(0.04), end_time: Some(0.05)), expect: Survive()),
             ],
             checks: [DtScaling(cases: [\"a\", \"b\"], tolerance: 1e-9)])"
        ),
    );
    let (out, report) = stress(&dir, &manifest, &[]);
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        stderr.contains("3 of the stress suite did not turn out as its manifest expects"),
        "{stderr}"
    );
    let report = report.expect("report.json");
    let cases = report["cases"].as_array().unwrap();
    let differences = |i: usize| cases[i]["differences"].to_string();
    assert_eq!(cases[0]["survived"], false);
    assert!(
        differences(0).contains("failed: step 20"),
        "{}",
        differences(0)
    );
    assert_eq!(cases[1]["survived"], true);
    assert!(
        differences(1).contains("NOT expected"),
        "{}",
        differences(1)
    );
    assert_eq!(cases[2]["as_expected"], true);
    assert_eq!(report["checks"][0]["as_expected"], false);
    assert!(stdout.contains("UNEXPECTED"), "{stdout}");
}

fn assert_user_error(out: &Output, pieces: &[&str]) {
    let (_, stderr) = text(out);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for p in pieces {
        assert!(stderr.contains(p), "stderr lacks {p:?}:\n{stderr}");
    }
}

#[test]
fn a_broken_manifest_names_the_file_and_the_field() {
    let dir = Scratch::new("stress", "broken");
    let scene = Path::new(ROOT).join("scenes/stress/nan.ron");
    let case = |name: &str, extra: &str| {
        format!("(name: \"{name}\", scene: {scene:?}, about: \"x\", {extra} expect: Survive())")
    };
    let cases = [
        (
            format!("Suite(cases: [{}, {}])", case("a", ""), case("a", "")),
            vec!["`cases[1].name` is \"a\"", "no other case has"],
        ),
        (
            format!("Suite(cases: [{}])", case("a", "ci: (dp: Some(-1.0)),")),
            vec!["`cases[0].ci.dp` is -1.0"],
        ),
        (
            format!(
                "Suite(cases: [{}], checks: [DtScaling(cases: [\"a\", \"b\"], tolerance: 0.1)])",
                case("a", "")
            ),
            vec!["`checks[0] (DtScaling).cases` is \"b\""],
        ),
        (
            format!(
                "Suite(cases: [(name: \"a\", scene: {scene:?}, about: \"x\",
                 expect: Survive(bounds: [(metric: Excluded, max: Some(1.0), until: Some(0.1))]))])"
            ),
            vec!["`cases[0].expect.bounds[0].until` is 0.1"],
        ),
        (
            format!(
                "Suite(cases: [(name: \"a\", scene: {scene:?}, about: \"x\",
                 expect: Survive(bounds: [(metric: Densty, max: Some(1.0))]))])"
            ),
            vec!["suite.ron:2:", "Densty"],
        ),
    ];
    for (text, pieces) in cases {
        let manifest = dir.write("suite.ron", &text);
        let (out, _) = stress(&dir, &manifest, &[]);
        assert_user_error(&out, &pieces);
    }
    let (out, _) = stress(&dir, &manifest(), &["--only", "no_such_case"]);
    assert_user_error(&out, &["--only no_such_case", "nan_velocity"]);
}

/// The scene fields the suite added: `run.max_clamped_steps` needs a dt_min to count
/// against, `Points` needs positions inside the domain, and a `velocity` needs the
/// scene's dimension.
#[test]
fn the_suites_scene_fields_are_validated() {
    let dir = Scratch::new("stress", "fields");
    let scene = |bodies: &str, run: &str| {
        format!(
            "Scene(name: \"t\", dimension: 2, domain: (min: [-0.05, -0.05], max: [0.45, 0.35]),
             resolution: Dp(0.02), bodies: [Tank(min: [0.0, 0.0], max: [0.4, 0.3]), {bodies}],
             run: (end_time: 0.01{run}))"
        )
    };
    let fluid = "Fluid(min: [0.0, 0.0], max: [0.2, 0.2])";
    let cases = [
        (
            scene(fluid, ", max_clamped_steps: Some(3)"),
            "max_clamped_steps",
            "`run.max_clamped_steps` is Some(3): expected a run.dt_min > 0",
        ),
        (
            scene("Points(positions: [[0.1, 0.1], [0.5, 0.1]])", ""),
            "[0.5, 0.1]",
            "`bodies[1] (Points).positions[1]` is [0.5, 0.1]: expected a point inside the domain",
        ),
        (
            scene("Points(positions: [])", ""),
            "positions",
            "`bodies[1] (Points).positions` is \"[]\"",
        ),
        (
            scene("Points(positions: [[0.1, 0.1, 0.1]])", ""),
            "[0.1, 0.1, 0.1]",
            "`bodies[1] (Points).positions[0]` is [0.1, 0.1, 0.1]: expected 2 components",
        ),
        (
            scene(
                "Fluid(min: [0.0, 0.0], max: [0.2, 0.2], velocity: Some([1.0, 0.0, 0.0]))",
                "",
            ),
            "velocity",
            "`bodies[1] (Fluid).velocity` is [1.0, 0.0, 0.0]: expected 2 components",
        ),
        (
            scene(
                "Points(positions: [[0.1, 0.1]], velocity: Some([1.0, NaN]))",
                "",
            ),
            "velocity",
            "`bodies[1] (Points).velocity` is [1.0, NaN]: expected finite numbers",
        ),
    ];
    // Each error points at its field: `at` is the field's key or element.
    for (text, at, piece) in cases {
        let path = dir.write("scene.ron", &text);
        let out = sluice_in(dir.path(), &["plan".as_ref(), path.as_os_str()]);
        let (line, col) = locate(&text, at);
        assert_user_error(
            &out,
            &[&format!("{}:{line}:{col}: ", path.display()), piece],
        );
    }
    // Valid, they build: two points at one place are two more fluid particles than the
    // moving block alone makes, and the walls are the same.
    let counts = |bodies: &str| {
        let path = dir.write(
            "scene.ron",
            &scene(bodies, ", dt_min: 1e-6, max_clamped_steps: Some(0)"),
        );
        let out = sluice_in(dir.path(), &["plan".as_ref(), path.as_os_str()]);
        let (stdout, stderr) = text(&out);
        assert!(out.status.success(), "{stderr}");
        let first = stdout.lines().next().unwrap().to_owned();
        let number = |after: &str| -> usize {
            let rest = &first[first.find(after).unwrap() + after.len()..];
            rest.split(' ').next().unwrap().parse().unwrap()
        };
        (number(": "), number(" fluid + "))
    };
    let block = "Fluid(min: [0.0, 0.0], max: [0.2, 0.2], velocity: Some([1.0, 0.0]))";
    let (fluid, boundary) = counts(block);
    let with_points = counts(&format!(
        "{block}, Points(positions: [[0.3, 0.2], [0.3, 0.2]])"
    ));
    assert_eq!(with_points, (fluid + 2, boundary));
}
