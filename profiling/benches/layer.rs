//! What the profiling layer costs per span: a step of the executor is a `step` span
//! around one span per system (about a dozen), so this cost times a dozen, over the
//! step's time, is the layer's share of a run. `cargo bench -p sluice-profiling`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use sluice_profiling::ProfileLayer;
use tracing_subscriber::layer::SubscriberExt;

/// Systems per step in the full pipeline (`sluice plan scenes/dam_break_2d.ron`).
const SYSTEMS: u32 = 10;
const STEPS: u32 = 200_000;

fn steps() -> Duration {
    let start = Instant::now();
    for i in 0..STEPS {
        let _step = tracing::info_span!("step", step = i).entered();
        for _ in 0..SYSTEMS {
            let _s = tracing::info_span!("interact", category = "PI").entered();
            black_box(i);
        }
    }
    start.elapsed()
}

fn main() {
    let bare = (0..3).map(|_| steps()).min().expect("three runs");
    let (layer, profile) = ProfileLayer::new();
    let subscriber = tracing_subscriber::registry().with(layer);
    let profiled = tracing::subscriber::with_default(subscriber, || {
        (0..3).map(|_| steps()).min().expect("three runs")
    });
    assert_eq!(profile.steps().len(), 3 * STEPS as usize);
    let per_step = (profiled.saturating_sub(bare)).as_secs_f64() / f64::from(STEPS);
    let per_span = per_step / f64::from(SYSTEMS + 1);
    println!(
        "profiling layer: {:.0} ns per span, {:.2} us per step of {SYSTEMS} systems",
        per_span * 1e9,
        per_step * 1e6
    );
    for (what, step_s) in [
        ("dam_break_2d, 5,401 particles, 2 threads", 1.8e-3),
        ("spheric_test2, 110,611 particles, 2 threads", 0.16),
    ] {
        println!(
            "  share of a {:.1} ms step ({what}): {:.3}%",
            step_s * 1e3,
            100.0 * per_step / step_s
        );
    }
}
