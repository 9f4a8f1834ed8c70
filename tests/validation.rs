//! The SPHERIC Test 2 validation at coarse resolutions through `sluice validate`: the
//! issue's bars on the 2D centre-line slice (6,700 fluid particles), and the 3D scene
//! itself at about 4,800 fluid particles, both over the first second.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_sluice");

fn score<'a>(run: &'a serde_json::Value, gauge: &str) -> &'a serde_json::Value {
    run["gauges"]
        .as_array()
        .expect("gauges")
        .iter()
        .find(|g| g["gauge"] == gauge)
        .unwrap_or_else(|| panic!("no gauge {gauge} in {run}"))
}

/// (numerical, measured) of a pair field such as `arrival`.
fn pair(g: &serde_json::Value, field: &str) -> (f64, f64) {
    let v = &g[field];
    let num = v[0]
        .as_f64()
        .unwrap_or_else(|| panic!("{} has no numerical {field}: {v}", g["gauge"]));
    (num, v[1].as_f64().expect("measured value"))
}

/// Runs `sluice validate` on a shipped scene over 0-1 s; its run's scores and the output
/// folder (removed by the caller once the plots are checked).
fn validate(scene: &str, dp: &str) -> (serde_json::Value, PathBuf) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!(
        "sluice-validation-{}-{}",
        std::process::id(),
        scene.replace(['/', '.'], "_")
    ));
    let result = Command::new(BIN)
        .current_dir(root)
        .env("WGPU_BACKEND", "vulkan")
        .args(["validate", scene, "--experiment"])
        .arg(root.join("../shared/data/spheric_test2/test_case_2_exp_data.dat"))
        .args(["--dp", dp, "--window", "0,1", "--out"])
        .arg(&out)
        .output()
        .expect("start sluice");
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let json = std::fs::read_to_string(out.join("validation.json")).expect("validation.json");
    let report: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
    let run = report["runs"][0].clone();
    assert!(
        run["fluid"].as_u64().unwrap() < 10_000,
        "not a coarse run: {run}"
    );
    (run, out)
}

/// The measured arrivals are SOURCE.md's: 0.190 s at H3, 0.354 s at H2.
fn arrivals(run: &serde_json::Value) -> ((f64, f64), (f64, f64)) {
    let h3 = pair(score(run, "H3"), "arrival");
    let h2 = pair(score(run, "H2"), "arrival");
    assert!((h3.1 - 0.19).abs() < 0.005 && (h2.1 - 0.354).abs() < 0.005);
    assert!(
        h3.0 < h2.0,
        "the front reached H2 ({h2:?}) before H3 ({h3:?})"
    );
    (h3, h2)
}

/// The bars, on the slice where the flow is as two-dimensional as the measured
/// one before the box: arrivals within 0.05 s, P1's impact at 0.40 +/- 0.05 s, H4's A_F
/// within 0.1 of 1.
#[test]
fn centre_line_slice_meets_the_arrival_impact_and_reservoir_bars() {
    let (run, out) = validate("scenes/spheric_test2_2d.ron", "0.01");
    std::fs::remove_dir_all(&out).ok();
    let ((h3, h3_exp), (h2, h2_exp)) = arrivals(&run);
    assert!(
        (h3 - h3_exp).abs() <= 0.05,
        "H3 arrival {h3} s, measured {h3_exp} s"
    );
    assert!(
        (h2 - h2_exp).abs() <= 0.05,
        "H2 arrival {h2} s, measured {h2_exp} s"
    );
    let (p1, _) = pair(score(&run, "P1"), "impact");
    assert!((p1 - 0.40).abs() <= 0.05, "P1 impact at {p1} s");
    let h4 = score(&run, "H4")["a_f"].as_f64().unwrap();
    assert!((h4 - 1.0).abs() < 0.1, "A_F of H4 over 0-1 s is {h4}");
}

/// The 3D scene at dp = 0.05, where h = 8.7 cm is a third of the box's height: the whole
/// pipeline (gauges, scores, plots) and the same physics, with the front's lag at this
/// resolution bounded rather than the 0.05 s (docs/validation.md: the lag
/// shrinks with dp, as it does on the 2D slice, from 0.07 s to 0.045 s).
#[test]
fn coarse_3d_dam_break_follows_the_experiment_over_the_first_second() {
    let (run, out) = validate("scenes/spheric_test2.ron", "0.05");
    for plot in [
        "series_H2.svg",
        "series_P1.svg",
        "af_vs_wall.svg",
        "pf_vs_particles.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(plot)).expect(plot);
        assert!(svg.starts_with("<svg"), "{plot}");
    }
    std::fs::remove_dir_all(&out).ok();
    let ((h3, h3_exp), (h2, h2_exp)) = arrivals(&run);
    assert!(
        (h3 - h3_exp).abs() < 0.09,
        "H3 arrival {h3} s, measured {h3_exp} s"
    );
    assert!(
        (h2 - h2_exp).abs() < 0.09,
        "H2 arrival {h2} s, measured {h2_exp} s"
    );
    let (p1, _) = pair(score(&run, "P1"), "impact");
    assert!((p1 - 0.40).abs() <= 0.05, "P1 impact at {p1} s");
    let h4 = score(&run, "H4")["a_f"].as_f64().unwrap();
    assert!((h4 - 1.0).abs() < 0.1, "A_F of H4 over 0-1 s is {h4}");
}
