use sluice_engine::gpu::GpuColumns;
use sluice_engine::scene;
use sluice_engine::{SimState, System};
use sluice_systems::probe::{Probe, ProbeGpu};

use crate::common::{DAM_2D, DAM_3D, gpu, moving_state};

/// A scene text with `gauges` added before its run.
fn with_gauges(scene: &str, gauges: &str) -> String {
    let end = scene.rfind(", run:").expect("the scene ends with its run");
    format!("{}, gauges: {gauges}{}", &scene[..end], &scene[end..])
}

/// Wet height gauges in the collapsing column and just ahead of it, a dry one far
/// downstream, and pressure sensors on the wall behind the column and on the floor
/// under it.
const GAUGES_2D: &str = "(interval: 0.001, heights: [
    (name: \"column\", from: Some(0.0), at: [0.1]),
    (name: \"front\", from: Some(0.0), at: [0.5]),
    (name: \"dry\", from: Some(0.0), at: [1.3])],
    pressures: [(name: \"wall\", at: [0.0, 0.05], normal: [1.0, 0.0]),
    (name: \"floor\", at: [0.2, 0.0], normal: [0.0, 1.0])])";
/// As `GAUGES_2D`, in the 3D tank.
const GAUGES_3D: &str = "(interval: 0.001, heights: [
    (name: \"column\", from: Some(0.0), at: [0.1, 0.15]),
    (name: \"front\", from: Some(0.0), at: [0.3, 0.1]),
    (name: \"dry\", from: Some(0.0), at: [0.7, 0.15])],
    pressures: [(name: \"wall\", at: [0.0, 0.15, 0.05], normal: [1.0, 0.0, 0.0]),
    (name: \"floor\", at: [0.1, 0.2, 0.0], normal: [0.0, 0.0, 1.0])])";

/// The scene's probe system, as `assemble` builds it.
fn probe(text: &str) -> Probe {
    let path = std::path::Path::new("parity.ron");
    let setup = scene::build(&scene::parse(path, text).unwrap(), path).unwrap();
    Probe::from_setup(&setup)
}

/// The row a fresh sample of `s` appends, and the state after it.
fn sample(s: &SimState, run: impl FnOnce(&mut SimState)) -> (SimState, Vec<f32>) {
    let mut s = s.clone();
    let rows = s.gauges.rows.len();
    run(&mut s);
    assert_eq!(s.gauges.rows.len(), rows + 1, "one row per sample");
    assert_eq!(s.gauges.times.len(), rows + 1, "one time per sample");
    let row = s.gauges.rows.last().unwrap().clone();
    (s, row)
}

/// The GPU probe (through `run_gpu`, as a GPU step runs it, and alone) appends the row
/// the CPU's appends, on a mid-run 2D and 3D dam break: same names, time stamp and
/// layout; wet heights within dp/400, a dry gauge at the bottom of its scan, both
/// pressures of each sensor within 1e-4 of their value, and none of them zero.
#[test]
fn probe_samples_the_same_gauges_on_cpu_and_gpu() {
    let Some(ctx) = gpu("probe_samples_the_same_gauges_on_cpu_and_gpu") else {
        return;
    };
    let mut g = GpuColumns::new(ctx);
    for (name, scene, gauges, steps) in [
        ("2D dam break", DAM_2D, GAUGES_2D, 2000),
        ("3D dam break", DAM_3D, GAUGES_3D, 800),
    ] {
        let text = with_gauges(scene, gauges);
        let s = moving_state(&text, steps);
        let mut probe = probe(&text);
        let (cpu_state, cpu) = sample(&s, |s| sluice_engine::run_alone(&mut probe, s).unwrap());
        for &f in probe.info().reads {
            // This scene's columns replace the last one's.
            g.wrote(f, false);
            g.to_device(&s, f);
        }
        // The executor opens a GPU step with the uniforms of the state.
        g.begin_step(&s.params, &s.grid.uniform(s.particles.len() as u32));
        let (gpu_state, gpu) = sample(&s, |s| {
            let info = probe.info();
            probe
                .run_gpu(&mut sluice_engine::View::new(info, s), &mut g)
                .unwrap()
        });
        assert_eq!(gpu_state.gauges.names, cpu_state.gauges.names, "{name}");
        assert_eq!(gpu_state.gauges.times, cpu_state.gauges.times, "{name}");
        assert_eq!(gpu.len(), cpu.len(), "{name}: row length");
        // The same shader on the same columns: the same bits.
        let alone =
            ProbeGpu::new(&g.ctx, &probe.heights, &probe.pressures, &s.params).row(&g.ctx, &s);
        assert_eq!(
            alone.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            gpu.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "{name}: the twin alone and through run_gpu"
        );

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
    }
}
