//! The CPU end state of `dam_break_2d` at 0.1 s, bit for bit as minted (see
//! `golden/mod.rs`): what every change of structure must leave as it is.

mod command;
mod golden;
mod launch;
mod scratch;

use command::{p, sluice_ok};
use scratch::Scratch;

#[test]
fn dam_break_2d_ends_bit_identical_to_its_golden_state() {
    let dir = Scratch::new("golden", "dam_break_2d");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dam_break_2d.ron");
    let out = dir.path().join("run");
    sluice_ok(&[
        "run",
        scene,
        "--end-time=0.1",
        "--threads=2",
        // The reference loop: the vector loops' sums depend on this CPU's lane width.
        "--simd=scalar",
        "--out",
        p(&out),
    ]);
    golden::assert_golden("dam_break_2d_0.1s", &out.join("checkpoint.bin"));
}
