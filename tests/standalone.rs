//! The project stands alone: no tracked file names the folder beside the repository
//! that the workplace keeps its reference material in, so a fresh clone with nothing
//! beside it builds, runs and tests.

use std::path::{Path, PathBuf};

/// Every file under `dir` but build outputs, run outputs and git's own.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("a readable folder") {
        let path = entry.expect("a folder entry").path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if path.is_dir() {
            if !matches!(name, "target" | ".git" | "out") {
                files(&path, out);
            }
        } else {
            out.push(path);
        }
    }
}

#[test]
fn no_file_reaches_outside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // Spelled in two parts, so that this file does not name it itself.
    let outside = ["..", "/shared"].concat();
    let mut all = Vec::new();
    files(root, &mut all);
    assert!(all.len() > 50, "{} files", all.len());
    let offenders: Vec<String> = all
        .iter()
        .filter(|path| {
            std::fs::read(path).is_ok_and(|bytes| {
                bytes
                    .windows(outside.len())
                    .any(|w| w == outside.as_bytes())
            })
        })
        .map(|path| path.strip_prefix(root).unwrap_or(path).display().to_string())
        .collect();
    assert!(
        offenders.is_empty(),
        "these files name {outside}: {offenders:?}"
    );
}

#[test]
fn the_experiment_ships_with_its_provenance() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/data/spheric_test2");
    for name in ["SOURCE.md", "GEOMETRY.md", "test_case_2_exp_data.dat"] {
        let len = std::fs::metadata(dir.join(name))
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .len();
        assert!(len > 1000, "{name}: {len} bytes");
    }
    let data = std::fs::read_to_string(dir.join("test_case_2_exp_data.dat")).unwrap();
    assert_eq!(data.len(), 1_139_690, "the file is the byte-for-byte copy SOURCE.md names");
}
