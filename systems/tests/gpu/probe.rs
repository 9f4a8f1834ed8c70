use sluice_engine::gpu::{GpuColumns, GpuContext};
use sluice_engine::{Backend, GaugeLog, Pipeline, SimState};
use sluice_systems::probe::{BATCH, Probe};

use crate::common::{DAM_2D, DAM_3D, gpu, moving_state, one_stage, setup};

/// A scene text with `gauges` added before its run.
fn with_gauges(scene: &str, gauges: &str) -> String {
    let end = scene.rfind(", run:").expect("the scene ends with its run");
    format!("{}, gauges: {gauges}{}", &scene[..end], &scene[end..])
}

/// Wet height gauges in the collapsing column and just ahead of it, a dry one far
/// downstream, pressure sensors on the wall behind the column and on the floor under
/// it, and the force on the tank.
const GAUGES_2D: &str = "(interval: 0.001, heights: [
    (name: \"column\", from: Some(0.0), at: [0.1]),
    (name: \"front\", from: Some(0.0), at: [0.5]),
    (name: \"dry\", from: Some(0.0), at: [1.3])],
    pressures: [(name: \"wall\", at: [0.0, 0.05], normal: [1.0, 0.0]),
    (name: \"floor\", at: [0.2, 0.0], normal: [0.0, 1.0])],
    forces: [(name: \"tank\", body: 0)])";
/// As `GAUGES_2D`, in the 3D tank, with the force on its box too.
const GAUGES_3D: &str = "(interval: 0.001, heights: [
    (name: \"column\", from: Some(0.0), at: [0.1, 0.15]),
    (name: \"front\", from: Some(0.0), at: [0.3, 0.1]),
    (name: \"dry\", from: Some(0.0), at: [0.7, 0.15])],
    pressures: [(name: \"wall\", at: [0.0, 0.15, 0.05], normal: [1.0, 0.0, 0.0]),
    (name: \"floor\", at: [0.1, 0.2, 0.0], normal: [0.0, 0.0, 1.0])],
    forces: [(name: \"tank\", body: 0), (name: \"box\", body: 1)])";

/// The scene's probe system, as `assemble` builds it.
fn probe(text: &str) -> Probe {
    Probe::from_setup(&setup(text))
}

/// The one row a fresh sample of `s` appends, as a one-stage pipeline on `backend`
/// leaves it (synced, as before any output), and the state after it.
fn sample(
    probe: Probe,
    backend: Backend,
    s: &SimState,
    ctx: Option<GpuContext>,
) -> (SimState, Vec<f32>) {
    let rows = s.gauges.rows.len();
    let s = one_stage(probe, backend, s, ctx).unwrap();
    assert_eq!(s.gauges.rows.len(), rows + 1, "one row per sample");
    assert_eq!(s.gauges.times.len(), rows + 1, "one time per sample");
    let row = s.gauges.rows.last().unwrap().clone();
    (s, row)
}

/// The GPU probe appends the row the CPU's appends, each as a one-stage pipeline, on a
/// mid-run 2D and 3D dam break: same names, time stamp and layout; wet heights within
/// dp/400, a dry gauge at the bottom of its scan, both pressures of each sensor within
/// 1e-4 of their value, and none of them zero; each force within 1e-4 of its magnitude
/// in every component (the same pair terms, summed in another order).
#[test]
fn probe_samples_the_same_gauges_on_cpu_and_gpu() {
    for (name, scene, gauges, steps) in [
        ("2D dam break", DAM_2D, GAUGES_2D, 2000),
        ("3D dam break", DAM_3D, GAUGES_3D, 800),
    ] {
        let Some(ctx) = gpu("probe_samples_the_same_gauges_on_cpu_and_gpu") else {
            return;
        };
        let text = with_gauges(scene, gauges);
        let s = moving_state(&text, steps);
        let (cpu_state, cpu) = sample(probe(&text), Backend::Cpu, &s, None);
        let (gpu_state, gpu) = sample(probe(&text), Backend::Gpu, &s, Some(ctx));
        let probe = probe(&text);
        assert_eq!(gpu_state.gauges.names, cpu_state.gauges.names, "{name}");
        assert_eq!(gpu_state.gauges.times, cpu_state.gauges.times, "{name}");
        assert_eq!(gpu.len(), cpu.len(), "{name}: row length");

        // Both scan the same points (the GPU repeats the CPU's running subtraction) and
        // sum the same neighbours in the same order; only the kernel's square root and
        // division and the interpolation's division round differently (a few ulp of the
        // mass). A crossing moves by the mass's rounding over its slope, far below a
        // scan step; only a mass within rounding of the limit at a local maximum could
        // make the two scans stop at different crossings.
        let step = 0.25 * s.params.dp;
        let heights = probe.heights.len();
        for (i, gauge) in probe.heights.iter().enumerate() {
            let (c, d) = (cpu[i], gpu[i]);
            assert!(
                (c - d).abs() <= 0.01 * step,
                "{name}: height {} cpu {c} gpu {d} (scan step {step})",
                gauge.name
            );
            if gauge.name == "dry" {
                assert_eq!((c, d), (0.0, 0.0), "{name}: a dry gauge reads its bottom");
            } else {
                assert!(c > 2.0 * s.params.dp, "{name}: {} is dry ({c})", gauge.name);
            }
        }
        // Shepard averages over the same neighbours: the weights round differently
        // (square root, division), by a few ulp each.
        for (j, gauge) in probe.pressures.iter().enumerate() {
            for (k, side) in ["wall", "fluid"].iter().enumerate() {
                let (c, d) = (cpu[heights + 2 * j + k], gpu[heights + 2 * j + k]);
                assert!(c > 0.0, "{name}: {} {side} pressure {c}", gauge.name);
                assert!(
                    (c - d).abs() <= 1e-4 * c,
                    "{name}: {} {side} pressure cpu {c} gpu {d}",
                    gauge.name
                );
            }
        }
        let dim = s.params.dim as usize;
        let first = heights + 2 * probe.pressures.len();
        for (j, gauge) in probe.forces.iter().enumerate() {
            let at = first + dim * j;
            let (c, d) = (&cpu[at..at + dim], &gpu[at..at + dim]);
            let size = c.iter().map(|x| x * x).sum::<f32>().sqrt();
            assert!(size > 0.0, "{name}: no force on {}", gauge.name);
            for k in 0..dim {
                assert!(
                    (c[k] - d[k]).abs() <= 1e-4 * size,
                    "{name}: force on {} component {k}: cpu {c:?} gpu {d:?}",
                    gauge.name
                );
            }
        }
        assert_eq!(
            cpu.len(),
            first + dim * probe.forces.len(),
            "{name}: row length"
        );
    }
}

/// Samples stay on the GPU and come back in batches: over more samples than a batch
/// holds, every step of a GPU probe makes one submit (the step's: a full batch is read
/// in its wait) and no buffer, and once synced the log holds every sample in order,
/// each the same bits (the same state sampled again).
#[test]
fn gauge_samples_come_back_in_batches_complete_and_in_order() {
    let Some(ctx) = gpu("gauge_samples_come_back_in_batches_complete_and_in_order") else {
        return;
    };
    let text = with_gauges(DAM_2D, GAUGES_2D);
    let mut s = moving_state(&text, 200);
    // The CPU steps that moved it sampled too: start the log afresh.
    s.gauges = GaugeLog::default();
    let mut pipeline = Pipeline::default();
    pipeline.push(probe(&text), Backend::Gpu);
    pipeline.set_gpu(GpuColumns::new(ctx));
    let counts = |p: &Pipeline| {
        let ctx = &p.gpu().expect("a GPU pipeline").ctx;
        (ctx.submits(), ctx.buffers_created())
    };
    let samples = BATCH + 3;
    // Each run a gauge interval and a half after the last: past a multiple, so due.
    let t0 = s.time;
    for k in 0..samples {
        s.time = t0 + k as f64 * 0.0015;
        let (submits, buffers) = counts(&pipeline);
        pipeline.run(&mut s).unwrap();
        let (after_submits, after_buffers) = counts(&pipeline);
        if k > 0 {
            assert_eq!(after_submits - submits, 1, "submits of sample {k}");
            assert_eq!(after_buffers - buffers, 0, "buffers made by sample {k}");
        }
        let held = if k + 1 < BATCH { 0 } else { BATCH };
        assert_eq!(
            s.gauges.rows.len(),
            held,
            "rows on the host after sample {k}"
        );
    }
    pipeline.sync(&mut s);
    let log = &s.gauges;
    assert_eq!(log.rows.len(), samples, "every sample, once");
    assert_eq!(log.times.len(), samples);
    assert!(
        log.times.windows(2).all(|t| t[0] < t[1]),
        "the samples in the order taken"
    );
    assert_eq!(log.times[0], t0);
    let bits = |row: &[f32]| row.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let first = bits(&log.rows[0]);
    assert!(log.rows[0].iter().any(|&x| x > 0.0), "a wet sample");
    for (k, row) in log.rows.iter().enumerate() {
        assert_eq!(bits(row), first, "sample {k} differs from the first");
    }
    // A sync with nothing held adds nothing.
    pipeline.sync(&mut s);
    assert_eq!(s.gauges.rows.len(), samples);
}
