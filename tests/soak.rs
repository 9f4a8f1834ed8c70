//! The soak example (`examples/soak.rs`), short: a run's outputs must not copy the run
//! so far. The checkpoint stays the same size while `gauges.csv` and `run.log` grow by
//! about the same at each output, and no fluid is lost.

use std::error::Error;

#[path = "../examples/soak.rs"]
mod soak;

#[test]
fn a_long_runs_outputs_cost_the_same_at_its_end_as_at_its_start() {
    // The binary's entry point parses the command line; the test calls `soak` instead.
    let _entry: fn() -> Result<(), Box<dyn Error>> = soak::main;
    let dir = tempfile::tempdir().unwrap();
    let args = soak::Args {
        scene: concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spheric_test2_2d.ron").into(),
        steps: 4000,
        every: 500,
        out: dir.path().join("run"),
        dp: Some(0.04),
        max_excluded: None,
    };
    let lines = soak::soak(&args).unwrap();
    assert_eq!(lines.len(), 8);
    let (first, last) = (&lines[0], &lines[lines.len() - 1]);
    assert_eq!(last.step, 4000);
    for l in &lines {
        assert_eq!(l.fluid + l.excluded, first.fluid + first.excluded, "{l:?}");
        assert!(l.rss_bytes > 0 && l.kinetic.is_finite(), "{l:?}");
        // The checkpoint's header once held the gauge series: it would grow by their
        // bytes. Now only the exclusions can change its size.
        let grown = l.checkpoint_bytes.abs_diff(first.checkpoint_bytes);
        assert!(grown < 200 + 100 * l.excluded as u64, "{l:?}");
    }
    assert!(last.gauges_bytes > 4 * first.gauges_bytes, "{last:?}");
    // A line per output, appended: the log grows by the same few lines each window.
    let steps = lines.windows(2).map(|w| w[1].log_bytes - w[0].log_bytes);
    assert!(
        steps.clone().all(|d| (100..1000).contains(&d)),
        "{:?}",
        steps.collect::<Vec<_>>()
    );
    let csv = std::fs::read_to_string(args.out.join("soak.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + lines.len());
}
