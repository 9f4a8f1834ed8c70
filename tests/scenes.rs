//! Every shipped scene (`scenes/*.ron`) loads, passes its checks and builds through
//! `sluice plan`, with fluid and boundary particles, under the name of its file (the
//! default output folder is `out/<name>`, so two scenes sharing a name would overwrite
//! each other's runs).

mod command;
mod launch;

use std::path::Path;

use command::{p, sluice_ok};

#[test]
fn every_shipped_scene_plans_under_its_own_name() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut scenes: Vec<_> = std::fs::read_dir(&dir)
        .expect("scenes/")
        .map(|e| e.expect("a scenes/ entry").path())
        .filter(|path| path.extension().is_some_and(|x| x == "ron"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 5, "{scenes:?}");
    for path in &scenes {
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("a file name");
        let stdout = sluice_ok(&["plan", p(path)]);
        let head = stdout.lines().next().unwrap_or_default();
        assert!(
            head.starts_with(&format!("scene {stem} (")),
            "{}: {head}",
            path.display()
        );
        let count = |what: &str| -> u64 {
            let before = head.split(what).next().expect("a count");
            let word = before.split_whitespace().last().expect("a count");
            word.parse()
                .unwrap_or_else(|_| panic!("{}: no {what} count in {head}", path.display()))
        };
        assert!(count(" fluid") > 0 && count(" boundary") > 0, "{head}");
        assert!(stdout.contains("interact"), "{}: {stdout}", path.display());
    }
}
