//! The example runs as `cargo run --example swap_a_system` would run it, and its
//! swapped system is the one that ran.

#[path = "../examples/swap_a_system.rs"]
mod example;

#[test]
fn the_example_swaps_the_filter_and_reads_its_profile_and_gauges() {
    // The example's own entry point, run as `cargo run --example` runs it.
    example::main().expect("the example runs");
    // Steps 1, 2... of a run of S steps: a filter every n steps runs (S - 1) / n times.
    let stock = example::experiment(None).unwrap();
    let often = example::experiment(Some(5)).unwrap();
    assert!(stock.steps > 10, "{}", stock.steps);
    assert_eq!(stock.filter_runs, (stock.steps - 1) / 30);
    assert_eq!(often.filter_runs, (often.steps - 1) / 5);
    let names: Vec<&str> = often.gauges.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "H2", "H3", "H4", "P1", "P1_fluid", "P2", "P2_fluid", "box_Fx", "box_Fy"
        ]
    );
    // H4 stands in the reservoir, 0.55 m deep, which has not begun to drain at 0.05 s.
    let h4 = often.gauges[2].1;
    assert!((0.5..0.56).contains(&h4), "H4 reads {h4}");
    assert!(
        often.gauges.iter().all(|(_, v)| v.is_finite()),
        "{:?}",
        often.gauges
    );
}
