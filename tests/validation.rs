//! The SPHERIC Test 2 validation at coarse resolutions through `sluice validate`: the
//! issue's bars on the 2D centre-line slice (6,700 fluid particles), and the 3D scene
//! itself at 5,016 fluid particles, both over the first second.

mod command;
mod launch;

use std::path::{Path, PathBuf};

use command::{p, sluice_ok};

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

/// Runs `sluice validate` on a shipped scene over `0,end` s with `extra` options; the
/// report and the output folder (removed by the caller once the plots are checked).
fn validate_report(
    scene: &str,
    dp: &str,
    end: &str,
    extra: &[&str],
) -> (serde_json::Value, PathBuf) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!(
        "sluice-validation-{}-{}-{}",
        std::process::id(),
        scene.replace(['/', '.'], "_"),
        extra.join("_").replace([',', '='], "_")
    ));
    let experiment = root.join("scenes/data/spheric_test2/test_case_2_exp_data.dat");
    let scene = root.join(scene);
    let window = format!("0,{end}");
    let mut args = vec![
        "validate",
        p(&scene),
        "--experiment",
        p(&experiment),
        "--dp",
        dp,
        "--window",
        &window,
        "--out",
        p(&out),
    ];
    args.extend_from_slice(extra);
    sluice_ok(&args);
    let json = std::fs::read_to_string(out.join("validation.json")).expect("validation.json");
    let report: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
    (report, out)
}

/// Runs `sluice validate` on a shipped scene over 0-1 s; its run's scores and the output
/// folder.
fn validate(scene: &str, dp: &str) -> (serde_json::Value, PathBuf) {
    let (report, out) = validate_report(scene, dp, "1", &[]);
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

/// The front's arrivals at H3 and H2 within `lag_ok` of the measured ones, P1's impact
/// at 0.40 +/- 0.05 s, and H4's A_F within 0.1 of 1.
fn meets_the_bars(run: &serde_json::Value, lag_ok: fn(f64) -> bool) {
    let (h3, h2) = arrivals(run);
    for (gauge, (num, exp)) in [("H3", h3), ("H2", h2)] {
        assert!(
            lag_ok((num - exp).abs()),
            "{gauge} arrival {num} s, measured {exp} s"
        );
    }
    let (p1, _) = pair(score(run, "P1"), "impact");
    assert!((p1 - 0.40).abs() <= 0.05, "P1 impact at {p1} s");
    let h4 = score(run, "H4")["a_f"].as_f64().unwrap();
    assert!((h4 - 1.0).abs() < 0.1, "A_F of H4 over 0-1 s is {h4}");
}

/// The bars, on the slice where the flow is as two-dimensional as the measured
/// one before the box: arrivals within 0.05 s, P1's impact at 0.40 +/- 0.05 s, H4's A_F
/// within 0.1 of 1.
#[test]
fn centre_line_slice_meets_the_arrival_impact_and_reservoir_bars() {
    let (run, out) = validate("scenes/spheric_test2_2d.ron", "0.01");
    std::fs::remove_dir_all(&out).ok();
    meets_the_bars(&run, |lag| lag <= 0.05);
}

/// The modern scheme (density diffusion, mDBC over three-layer walls, Symplectic) on
/// the same slice, against the same bars (at 1 s: H3 0.048 s late, H2 0.024 s, P1's
/// impact at 0.417 s, H4's A_F 1.032).
#[test]
fn centre_line_slice_with_the_modern_scheme_meets_the_same_bars() {
    let (run, out) = validate("scenes/spheric_test2_2d_modern.ron", "0.01");
    std::fs::remove_dir_all(&out).ok();
    meets_the_bars(&run, |lag| lag <= 0.05);
    let (num, exp) = pair(score(&run, "P1"), "impact");
    assert!(
        (num - exp).abs() <= 0.05,
        "P1 impact at {num} s, measured {exp} s"
    );
}

/// The pressure bar for the modern scheme: P1's impact within 0.05 s of the
/// measured one (0.392 s) and its first peak within a factor of 2 of the measured 11.2
/// kPa, on the fluid-side probe. It is checked in 3D, at dp = 0.05 over 0-0.6 s, where
/// the water goes round the box as it did in the tank (18.0 kPa at 0.446 s). On the 2D
/// slice no water goes round and the whole front stops on the box's face: the slice's
/// first peak is 49-82 kPa whatever the scheme's options (docs/validation.md, "The
/// modern scheme on the 2D slice"), weak compressibility's water hammer. The 2011
/// scheme's probe reads 24.1 kPa here, over the bar.
#[test]
fn the_modern_scheme_brings_p1s_first_impact_within_a_factor_of_two() {
    let (report, out) = validate_report("scenes/spheric_test2_modern.ron", "0.05", "0.6", &[]);
    std::fs::remove_dir_all(&out).ok();
    let run = &report["runs"][0];
    let probe = score(run, "P1_fluid");
    let (num, exp) = pair(probe, "impact");
    assert!((exp - 0.392).abs() < 0.005, "measured impact {exp} s");
    assert!(
        (num - exp).abs() <= 0.05,
        "P1_fluid impact at {num} s, measured {exp} s"
    );
    let peak = |k: usize| {
        probe["first_peak"][k][1]
            .as_f64()
            .unwrap_or_else(|| panic!("P1_fluid has no first peak: {probe}"))
    };
    let (num, exp) = (peak(0), peak(1));
    assert!((exp - 11_239.0).abs() < 1.0, "measured first peak {exp} Pa");
    assert!(
        num <= 2.0 * exp && num >= exp / 2.0,
        "P1_fluid first peak {num} Pa, measured {exp} Pa"
    );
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
        "summary_vs_wall.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(plot)).expect(plot);
        assert!(svg.starts_with("<svg"), "{plot}");
    }
    std::fs::remove_dir_all(&out).ok();
    meets_the_bars(&run, |lag| lag < 0.09);
}

/// Two pipelines in one validation: each resolution runs on both, in folders of their
/// own, and the gauges (the GPU's `gauge` system against the CPU's) score alike, up to
/// the parity of two runs that differ in float rounding over 2,000 steps.
#[test]
fn validation_compares_pipelines_run_by_run() {
    let (report, out) = validate_report(
        "scenes/spheric_test2_2d.ron",
        "0.02",
        "0.45",
        &["--backend", "cpu,gpu"],
    );
    let runs = report["runs"].as_array().expect("runs");
    let backends: Vec<&str> = runs
        .iter()
        .map(|r| r["backend"].as_str().unwrap())
        .collect();
    assert_eq!(backends, ["cpu", "gpu"]);
    for folder in ["dp_0.02", "dp_0.02-gpu"] {
        assert!(out.join(folder).join("record.json").is_file(), "{folder}");
    }
    let table = std::fs::read_to_string(out.join("validation.md")).expect("validation.md");
    assert!(
        table.contains("| cpu | 0.02 |") && table.contains("| gpu | 0.02 |"),
        "{table}"
    );
    std::fs::remove_dir_all(&out).ok();
    let (cpu, gpu) = (&runs[0], &runs[1]);
    assert_eq!(cpu["particles"], gpu["particles"]);
    // Heights integrate mass over a column and agree to 1e-3; eq. 8 pressures sample
    // the impact's spikes, where a rounding-level difference moves a peak by a sample
    // (2.7% on P2's P_F on lavapipe), so their bound is relative.
    for (gauge, bound) in [
        ("H2", 0.005),
        ("H3", 0.005),
        ("H4", 0.005),
        ("P1", 0.05),
        ("P2", 0.05),
    ] {
        let (c, g) = (score(cpu, gauge), score(gpu, gauge));
        for field in ["a_f", "p_f"] {
            let (a, b) = (c[field].as_f64().unwrap(), g[field].as_f64().unwrap());
            assert!(
                (a - b).abs() <= bound * a.abs().max(1.0),
                "{gauge} {field}: cpu {a}, gpu {b}"
            );
        }
    }
    for (gauge, field) in [("H3", "arrival"), ("H2", "arrival"), ("P1", "impact")] {
        let (c, g) = (
            pair(score(cpu, gauge), field),
            pair(score(gpu, gauge), field),
        );
        assert!(
            (c.0 - g.0).abs() <= 0.003,
            "{gauge} {field}: cpu {} s, gpu {} s",
            c.0,
            g.0
        );
    }
}
