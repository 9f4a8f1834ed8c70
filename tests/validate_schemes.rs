//! `sluice validate` with several scenes: each scene's runs in a folder of its own, one
//! table with each run's scheme and cost beside its error, and the summary figures.

mod command;
mod launch;

use std::path::Path;

use command::{p, sluice, sluice_ok};

#[test]
fn two_schemes_share_one_table_and_one_summary() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let slice = root.join("scenes/spheric_test2_2d.ron");
    // The same scene under another name stands for a second scheme: identical physics,
    // so identical errors, which the table must show on rows of their own.
    let text = std::fs::read_to_string(&slice).unwrap();
    let other = dir.path().join("other.ron");
    std::fs::write(
        &other,
        text.replace("name: \"spheric_test2_2d\"", "name: \"other_scheme\""),
    )
    .unwrap();
    let out = dir.path().join("out");
    let experiment = root.join("scenes/data/spheric_test2/test_case_2_exp_data.dat");
    let args = [
        "validate",
        p(&slice),
        p(&other),
        "--experiment",
        p(&experiment),
        "--dp",
        "0.04",
        "--window",
        "0,0.5",
        "--out",
        p(&out),
    ];
    let table = sluice_ok(&args);
    for scheme in ["spheric_test2_2d", "other_scheme"] {
        assert!(
            out.join(scheme).join("dp_0.04/record.json").exists(),
            "{scheme}"
        );
        assert!(
            table.contains(&format!("| {scheme} | cpu | 0.04 |")),
            "{table}"
        );
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("validation.json")).unwrap())
            .unwrap();
    let runs = report["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["scheme"], "spheric_test2_2d");
    assert_eq!(runs[1]["scheme"], "other_scheme");
    assert_eq!(
        runs[0]["gauges"], runs[1]["gauges"],
        "same physics, same score"
    );
    assert!(runs.iter().all(|r| r["wall_s"].as_f64().unwrap() > 0.0));
    for plot in [
        "summary_vs_wall.svg",
        "summary_vs_particles.svg",
        "af_vs_wall.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(plot)).expect(plot);
        assert!(
            svg.contains("other_scheme") && svg.contains("paper 1M"),
            "{plot}"
        );
    }
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
    assert!(md.contains("heights H1-H4 mean abs(A_F - 1)"), "{md}");

    // Two scenes of one name would write their runs into one folder.
    let same = sluice(&[
        "validate",
        p(&slice),
        p(&slice),
        "--experiment",
        p(&experiment),
        "--out",
        p(&out),
    ]);
    let stderr = String::from_utf8_lossy(&same.stderr);
    assert!(
        !same.status.success() && stderr.contains("also named"),
        "{stderr}"
    );
}
