//! `sluice run --profile`, `sluice bench` and `sluice profile-diff` end to end: the
//! profile accounts for the step's time, names every system of the plan with its
//! category, round-trips through its JSON, and the bench reaches the counts asked for.

use std::path::Path;

#[path = "common/adapter.rs"]
mod adapter;
mod command;
mod launch;
mod scratch;

use adapter::gpu_or_skip;
use command::{p, sluice, sluice_ok};

use scratch::Scratch;
use sluice_profiling::Report;

fn scene_path(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

/// Profiles `scene` for `steps` steps after a warm-up of 5, with `extra` options.
fn profile(scene: &Path, dir: &Path, steps: u32, extra: &[&str]) -> (Report, String) {
    let mut args = vec![
        "run",
        p(scene),
        "--no-output",
        "--warmup=5",
        "--trace-steps=10",
        "--profile",
        p(dir),
    ];
    let steps = format!("--steps={steps}");
    args.push(&steps);
    args.extend_from_slice(extra);
    sluice_ok(&args);
    let text = std::fs::read_to_string(dir.join("profile.json")).expect("profile.json");
    (Report::from_json(&text).expect("profile.json parses"), text)
}

#[test]
fn a_profile_accounts_for_the_step_and_names_every_system_of_the_plan() {
    let dir = Scratch::new("profile", "dam_break");
    let scene = scene_path("dam_break_2d.ron");
    let (report, text) = profile(&scene, dir.path(), 60, &["--threads=2"]);

    assert_eq!(report.run.rate.steps, 60);
    assert_eq!(report.run.rate.warmup_steps, 5);
    assert_eq!(report.step.count, 60);
    assert_eq!(
        report.scene.particles,
        report.scene.fluid + report.scene.boundary
    );
    assert_eq!(report.machine.threads, 2);

    // The rows of the steps (systems and transfers) add up to the measured step time.
    let rows: f64 = report
        .systems
        .iter()
        .filter(|s| s.category != "output")
        .map(|s| s.time.host.total_s)
        .sum();
    let steps = report.step.total_s;
    assert!(
        (rows / steps - 1.0).abs() < 0.05,
        "systems add up to {rows} s, steps took {steps} s"
    );
    // And the steps to the run's wall time.
    assert!(
        (steps / report.run.rate.wall_s - 1.0).abs() < 0.05,
        "steps {steps} s, wall {} s",
        report.run.rate.wall_s
    );

    // Every system of the plan, with its category and backend, and nothing else.
    let setup = sluice_engine::scene::load(&scene)
        .and_then(|s| sluice_engine::scene::build(&s, &scene))
        .expect("the shipped scene builds");
    let pipeline = sluice_systems::assemble(&setup);
    for stage in pipeline.stages() {
        let info = stage.system.info();
        let row = report
            .system(info.name)
            .unwrap_or_else(|| panic!("no row for {}", info.name));
        assert_eq!(row.category, info.category.as_str(), "{}", info.name);
        assert_eq!(row.backend, "cpu", "{}", info.name);
        assert!(row.runs > 0 && row.time.host.total_s > 0.0, "{}", info.name);
        assert!(
            row.time.host.median_s <= row.time.host.p95_s
                && row.time.host.p95_s <= row.time.host.max_s,
            "{}: {:?}",
            info.name,
            row.time.host
        );
    }
    for row in &report.systems {
        assert!(
            pipeline.contains(&row.name),
            "row {} is not a system of the plan",
            row.name
        );
    }
    // Shepard runs every 30 steps: twice in steps 6..=65.
    assert_eq!(report.system("filter").unwrap().runs, 2);
    let shares: f64 = report.categories.iter().map(|c| c.time.share_pct).sum();
    assert!((shares - 100.0).abs() < 5.0, "category shares {shares}%");

    // The JSON round-trips, and every other file is there.
    let again = Report::from_json(&report.to_json()).unwrap();
    assert_eq!(again, report);
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(serde_json::to_value(&report).unwrap(), value);
    let md = std::fs::read_to_string(dir.path().join("profile.md")).unwrap();
    for stage in pipeline.stages() {
        assert!(
            md.contains(&format!("| {} |", stage.system.info().name)),
            "{md}"
        );
    }
    for (svg, label) in [("breakdown.svg", "PI"), ("systems.svg", "interact (cpu)")] {
        let t = std::fs::read_to_string(dir.path().join(svg)).unwrap();
        assert!(t.starts_with("<svg") && t.contains(label), "{svg}");
    }
    let trace: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("trace.json")).unwrap())
            .unwrap();
    let events = trace["traceEvents"].as_array().unwrap();
    let steps_traced = events.iter().filter(|e| e["name"] == "step").count();
    assert_eq!(steps_traced, 10, "--trace-steps=10");
    assert!(
        events
            .iter()
            .any(|e| e["name"] == "interact" && e["ph"] == "X")
    );
}

#[test]
fn a_pipeline_without_shepard_has_no_filter_row() {
    let dir = Scratch::new("profile", "no_shepard");
    let text = std::fs::read_to_string(scene_path("dam_break_2d.ron"))
        .unwrap()
        .replace(
            "    run: (",
            "    physics: (shepard_every: None, xsph: None),\n    run: (",
        );
    let scene = dir.write("no_shepard.ron", &text);
    let (report, _) = profile(&scene, &dir.path().join("profile"), 40, &[]);
    assert!(report.system("filter").is_none(), "{:?}", report.systems);
    assert!(report.system("interact").is_some());
}

#[test]
fn profile_diff_of_a_profile_with_itself_is_all_ones() {
    let dir = Scratch::new("profile", "diff");
    let scene = scene_path("dam_break_2d.ron");
    profile(&scene, dir.path(), 20, &[]);
    let json = dir.path().join("profile.json");
    let out = sluice_ok(&["profile-diff", p(&json), p(&json)]);
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("| "))
        .skip(1)
        .collect();
    assert!(rows.len() >= 10, "{out}");
    for row in rows {
        assert!(row.ends_with("| 1.00 |"), "{row}");
    }
    let bad = dir.write("bad.json", "{\"scene\": 3}");
    let out = sluice(&["profile-diff", p(&bad), p(&json)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.json:1:") && stderr.contains("not a Sluice profile"),
        "{stderr}"
    );
}

/// `--particles` is met by choosing dp, within a few percent, and the chart, the
/// table and the JSON are written.
#[test]
fn bench_reaches_the_particle_counts_asked_for() {
    let dir = Scratch::new("profile", "bench");
    let scene = scene_path("dam_break_2d.ron");
    let out = sluice_ok(&[
        "bench",
        p(&scene),
        "--particles=1k,4k",
        "--steps=5",
        "--warmup=1",
        "--threads=1",
        "--out",
        p(dir.path()),
    ]);
    let cases: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("bench.json")).unwrap())
            .unwrap();
    let cases = cases.as_array().unwrap();
    assert_eq!(cases.len(), 2, "{out}");
    for (case, target) in cases.iter().zip([1000.0, 4000.0]) {
        let n = case["particles"].as_f64().unwrap();
        assert!(
            (n / target - 1.0).abs() < 0.05,
            "{n} particles for {target}"
        );
        assert_eq!(case["steps"], 5);
        assert_eq!(case["speedup_vs_cpu"], 1.0);
        assert!(case["pips"].as_f64().unwrap() > 0.0);
    }
    assert!(cases[0]["dp"].as_f64() > cases[1]["dp"].as_f64());
    let svg = std::fs::read_to_string(dir.path().join("bench.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("steps/s"));
    let md = std::fs::read_to_string(dir.path().join("bench.md")).unwrap();
    assert_eq!(md.lines().count(), 4, "{md}");
}

/// On the GPU the profile names the adapter and times every GPU system by timestamps.
#[test]
fn a_gpu_profile_has_the_adapter_and_each_systems_gpu_time() {
    let scene = scene_path("dam_break_2d.ron");
    // One step on the GPU first, to tell a machine without one.
    if !gpu_or_skip(
        p(&scene),
        "a_gpu_profile_has_the_adapter_and_each_systems_gpu_time",
    ) {
        return;
    }
    let dir = Scratch::new("profile", "gpu");
    let (report, _) = profile(&scene, dir.path(), 10, &["--backend=gpu"]);
    let adapter = report.machine.adapter.as_ref().expect("adapter");
    assert!(!adapter.name.is_empty());
    for name in ["bin", "sort", "interact", "integrate"] {
        let row = report.system(name).unwrap();
        assert_eq!(row.backend, "gpu");
        if adapter.timestamps {
            let gpu = row
                .time
                .gpu
                .as_ref()
                .unwrap_or_else(|| panic!("no GPU time: {name}"));
            assert_eq!(gpu.count, 10, "{name}");
            assert!(gpu.total_s > 0.0);
        }
    }
    assert!(
        report.system("download").is_some(),
        "the step's readback is a transfer row"
    );
    // One submit a step once the columns are on the GPU (after the warm-up; 100 steps
    // measured 1.0). Uploads between stages, should any come back, would each add one.
    let submits = report
        .submits_per_step
        .expect("a GPU run counts its submits");
    assert!((1.0..1.5).contains(&submits), "{submits} submits per step");
}
