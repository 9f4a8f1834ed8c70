//! Golden end states: a fingerprint of a run's last checkpoint, compared with one minted
//! on purpose and kept in `tests/golden/`. A restructuring of the code must leave the CPU
//! results bit-identical; a change of physics re-mints them (`SLUICE_MINT_GOLDEN=1`) and
//! says why in its commit.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use sluice_engine::output::Checkpoint;

/// FNV-1a, 64 bits: enough to tell two states apart, and no dependency.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// One line per persistent column (its hash), then the clock and the run's counters, all
/// as bits: what a bit-identical run reproduces, and nothing that depends on wall time or
/// on the output format.
pub fn fingerprint(c: &Checkpoint) -> String {
    let p = &c.particles;
    let columns: [(&str, &[u8]); 8] = [
        ("pos", bytemuck::cast_slice(&p.pos)),
        ("vel", bytemuck::cast_slice(&p.vel)),
        ("vel_prev", bytemuck::cast_slice(&p.vel_prev)),
        ("rho", bytemuck::cast_slice(&p.rho)),
        ("rho_prev", bytemuck::cast_slice(&p.rho_prev)),
        ("press", bytemuck::cast_slice(&p.press)),
        ("kind", bytemuck::cast_slice(&p.kind)),
        ("id", bytemuck::cast_slice(&p.id)),
    ];
    let h = &c.header;
    let mut s = String::new();
    writeln!(s, "particles {}", p.len()).unwrap();
    for (name, bytes) in columns {
        writeln!(s, "{name} {:016x}", fnv1a(bytes)).unwrap();
    }
    writeln!(s, "step {}", h.step).unwrap();
    writeln!(s, "time {:016x} ({})", h.time.to_bits(), h.time).unwrap();
    writeln!(s, "dt {:08x} ({})", h.dt.to_bits(), h.dt).unwrap();
    writeln!(s, "pairs {}", h.stats.pairs).unwrap();
    writeln!(
        s,
        "dt_range {:08x} {:08x}",
        h.stats.dt_min.to_bits(),
        h.stats.dt_max.to_bits()
    )
    .unwrap();
    writeln!(s, "clamped_steps {}", h.stats.clamped_steps).unwrap();
    writeln!(s, "exclusions {}", h.exclusions.len()).unwrap();
    s
}

fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.txt"))
}

/// Asserts the checkpoint at `path` matches the golden `name`, or mints it when
/// `SLUICE_MINT_GOLDEN` is set.
pub fn assert_golden(name: &str, path: &Path) {
    let c = Checkpoint::read(path).expect("the run's last checkpoint reads back");
    let got = fingerprint(&c);
    let file = golden_path(name);
    if std::env::var_os("SLUICE_MINT_GOLDEN").is_some() {
        std::fs::write(&file, &got).expect("write the golden file");
        return;
    }
    let want = std::fs::read_to_string(&file)
        .unwrap_or_else(|e| panic!("{}: {e} (mint it with SLUICE_MINT_GOLDEN=1)", file.display()));
    assert!(
        got == want,
        "{name}: the end state is no longer bit-identical to the golden one\n\
         golden ({}):\n{want}\nthis run:\n{got}",
        file.display()
    );
}
