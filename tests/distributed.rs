//! A distributed run, its ranks as threads of this process (`comm::Local`): the same
//! pipeline on each rank's slab, with `exchange`, `agree` and `migrate`,
//! ends with the particles of the one-process run, bit for bit.

mod common;

use std::sync::Arc;

use common::{parse, setup, shipped, simulation};
use glam::Vec3;
use sluice_engine::Simulation;
use sluice_engine::comm::{Comm, Local};
use sluice_engine::scene::Scene;
use sluice_systems::link::{Link, partition};

/// Every particle's (id, position, velocity, density, kind) as bits, by id.
type Bits = Vec<(u32, [u32; 3], [u32; 3], u32, u32)>;

fn bits(sims: &[Simulation]) -> Bits {
    let v3 = |v: Vec3| v.to_array().map(f32::to_bits);
    let mut all: Bits = sims
        .iter()
        .flat_map(|s| {
            let p = &s.state.particles;
            (0..p.len()).map(|i| {
                (
                    p.id[i],
                    v3(p.pos[i]),
                    v3(p.vel[i]),
                    p.rho[i].to_bits(),
                    p.kind[i].0,
                )
            })
        })
        .collect();
    all.sort_by_key(|b| b.0);
    all
}

/// Asserts the ranks' particles are the one process's, bit for bit; `what` says which
/// run failed.
fn assert_same(sims: &[Simulation], want: &Bits, what: &str) {
    let got = bits(sims);
    assert_eq!(got.len(), want.len(), "{what}: particles");
    let first = got.iter().zip(want).position(|(a, b)| a != b);
    assert!(
        first.is_none(),
        "{what}: particle {:?} differs",
        first.map(|i| want[i].0)
    );
}

/// The pairs the ranks counted, summed, are the one process's: a rank counts the pairs
/// of the particles it owns, not those of its halo (their owners count them).
fn assert_pairs(sims: &[Simulation], one: &Simulation, what: &str) {
    let summed: u64 = sims.iter().map(|s| s.state.stats.pairs).sum();
    assert_eq!(
        summed, one.state.stats.pairs,
        "{what}: pairs summed over the ranks"
    );
}

/// `scene` on `ranks` ranks, each a thread with its part of the scene and the
/// distributed pipeline, driven by `drive` (with the rank's link); what each returns,
/// in rank order.
fn on_ranks<T: Send>(
    scene: &Scene,
    ranks: usize,
    drive: impl Fn(Simulation, &Link) -> T + Sync,
) -> Vec<T> {
    let world = Local::world(ranks);
    std::thread::scope(|s| {
        let handles: Vec<_> = world
            .into_iter()
            .map(|comm| {
                let drive = &drive;
                s.spawn(move || {
                    let mut setup = setup(scene);
                    let link = partition(&mut setup, Arc::new(comm) as Arc<dyn Comm>).unwrap();
                    let pipeline = sluice_systems::assemble_distributed(&setup, link.clone());
                    let sim = Simulation {
                        state: setup.state,
                        pipeline,
                    };
                    drive(sim, &link)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// `scene` run `steps` steps on `ranks` ranks; every rank's state at the end, and
/// the dt and time each ended with.
fn run(scene: &Scene, ranks: usize, steps: usize) -> (Vec<Simulation>, Vec<(u32, u64)>) {
    let sims = on_ranks(scene, ranks, |mut sim, _| {
        for _ in 0..steps {
            sim.step().unwrap();
        }
        sim
    });
    let clocks = sims
        .iter()
        .map(|s| (s.state.dt.to_bits(), s.state.time.to_bits()))
        .collect();
    (sims, clocks)
}

fn one_process(scene: &Scene, steps: usize) -> Simulation {
    let mut sim = simulation(scene);
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

/// The 2D dam break over 400 steps (the collapse under way, Shepard filters and Euler
/// steps among them) on 2 and 4 ranks: every particle as in the one-process run, bit for
/// bit, and every rank on the same clock.
#[test]
fn two_and_four_ranks_end_as_one_process_bit_for_bit() {
    let scene = shipped("dam_break_2d.ron", 0.01);
    let steps = 400;
    let one = one_process(&scene, steps);
    let want = bits(std::slice::from_ref(&one));
    let clock = (one.state.dt.to_bits(), one.state.time.to_bits());
    for ranks in [2, 4] {
        let (sims, clocks) = run(&scene, ranks, steps);
        assert!(
            clocks.iter().all(|c| *c == clock),
            "{ranks} ranks: {clocks:?} against {clock:?}"
        );
        assert_same(&sims, &want, &format!("{ranks} ranks"));
        assert_pairs(&sims, &one, &format!("{ranks} ranks"));
        // Every rank holds some of the fluid: the slabs cut through it.
        assert!(
            sims.iter()
                .all(|s| s.state.particles.count(sluice_engine::Kind::FLUID) > 0)
        );
    }
}

/// A 3D dam break against a box, with mDBC and density diffusion, on 2 ranks (at this
/// dp mDBC's corner ghost nodes make the halo 0.62 m: 3 ranks do not fit).
#[test]
fn a_3d_dam_break_with_mdbc_on_two_ranks_ends_as_one_process() {
    let scene = parse(
        "Scene(name: \"d3\", dimension: 3,
        domain: (min: [-0.1, -0.1, -0.1], max: [1.7, 0.4, 0.7]), resolution: Dp(0.04),
        physics: (boundary: Modified, density_diffusion: Some((kind: Fourtakas, delta: 0.1))),
        bodies: [Tank(min: [0.0, 0.0, 0.0], max: [1.6, 0.3, 0.6], layers: 3),
        Solid(min: [1.0, 0.1, 0.0], max: [1.1, 0.2, 0.1], layers: 3),
        Fluid(min: [0.0, 0.0, 0.0], max: [0.9, 0.3, 0.3])], run: (end_time: 1.0))",
    );
    // With the no-penetration correction too, `deflect` reading the halo's walls, on
    // into the front's run along the floor (0.1 s), where it turns particles back.
    let mut deflected = scene.clone();
    deflected.physics.no_penetration = true;
    for (scene, steps, what) in [
        (&scene, 150, "2 ranks"),
        (&deflected, 400, "2 ranks, no_penetration"),
    ] {
        let one = one_process(scene, steps);
        let want = bits(std::slice::from_ref(&one));
        if scene.physics.no_penetration {
            let d = &one.state.particles.deflection;
            assert!(
                d.iter().any(|d| *d != glam::Vec3::ZERO),
                "nothing deflected"
            );
        }
        let (sims, _) = run(scene, 2, steps);
        assert_pairs(&sims, &one, what);
        assert!(
            sims.iter()
                .all(|s| s.state.particles.count(sluice_engine::Kind::FLUID) > 0)
        );
        assert_same(&sims, &want, what);
    }
}

/// The 2D slice of SPHERIC Test 2 through the box's impact (to 0.5 s) on 2 and 3
/// ranks: every gauge row as one process's. Heights and pressures are read on the rank
/// that owns their point, so they are the same bits; the force on the box is a sum of
/// the ranks' partial sums, in another order, so within rounding of its largest value.
#[test]
fn gauges_read_on_their_owners_rank_match_one_process() {
    let mut scene = shipped("spheric_test2_2d.ron", 0.02);
    scene.run.end_time = 0.5;
    let mut one = simulation(&scene);
    one.run_until(0.5).unwrap();
    let want = &one.state.gauges;
    let force: Vec<usize> = (0..want.names.len())
        .filter(|&i| want.names[i].starts_with("box_F"))
        .collect();
    let largest = want
        .rows
        .iter()
        .flat_map(|r| force.iter().map(|&i| r[i].abs()))
        .fold(0.0, f32::max);
    assert!(largest > 100.0, "the front reached the box: {largest} N/m");
    // On 3 ranks with `run.overlap`: the Shepard filter's refresh split around the
    // sweep.
    for ranks in [2, 3] {
        let mut scene = scene.clone();
        scene.run.overlap = ranks == 3;
        let logs = on_ranks(&scene, ranks, |mut sim, _| {
            sim.run_until(0.5).unwrap();
            sim.state.gauges
        });
        for got in &logs {
            assert_eq!(got.times, want.times, "{ranks} ranks: sample times");
            for (t, (g, w)) in got.rows.iter().zip(&want.rows).enumerate() {
                for i in 0..w.len() {
                    if force.contains(&i) {
                        let gap = (g[i] - w[i]).abs();
                        assert!(
                            gap <= 1e-5 * largest,
                            "{ranks} ranks, {} at row {t}: {} vs {}",
                            want.names[i],
                            g[i],
                            w[i]
                        );
                    } else {
                        assert_eq!(
                            g[i].to_bits(),
                            w[i].to_bits(),
                            "{ranks} ranks, {} at row {t}: {} vs {}",
                            want.names[i],
                            g[i],
                            w[i]
                        );
                    }
                }
            }
        }
    }
}

/// The 2D dam break on 3 ranks with a tight balance (2%): as the water runs along the
/// tank the ranks cut the domain again, each time on every rank, moving particles to
/// their new owners, and the run still ends as one process, bit for bit.
#[test]
fn a_run_that_cuts_its_domain_again_ends_as_one_process() {
    let mut scene = shipped("dam_break_2d.ron", 0.01);
    scene.run.rebalance = 0.02;
    let steps = 600;
    let want = bits(std::slice::from_ref(&one_process(&scene, steps)));
    let ends = on_ranks(&scene, 3, |mut sim, link| {
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let cut = link.cut();
        let kind = &sim.state.particles.kind;
        let load: u64 = kind.iter().map(|&k| cut.load(k)).sum();
        drop(cut);
        (sim, link.recuts(), load)
    });
    let recuts: Vec<usize> = ends.iter().map(|e| e.1).collect();
    assert!(recuts[0] >= 2, "cut again {} times", recuts[0]);
    assert!(recuts.iter().all(|&r| r == recuts[0]), "{recuts:?}");
    let loads = ends.iter().map(|e| e.2);
    let imbalance = sluice_engine::decompose::imbalance(loads);
    assert!(imbalance < 0.1, "{imbalance}");
    let sims: Vec<Simulation> = ends.into_iter().map(|e| e.0).collect();
    assert_same(&sims, &want, "3 ranks");
}

/// Symplectic on 2 and 3 ranks: `refresh` hands each halo its owner's half-step state
/// before the second sweep and the ranks agree on the next dt, so the 2D dam break
/// (300 steps) ends as one process, bit for bit; and so does the modern 2D slice of
/// SPHERIC Test 2 (Symplectic, mDBC and density diffusion) through the first 0.1 s,
/// with `run.overlap` too: the interior interacts while each refresh travels.
#[test]
fn symplectic_on_several_ranks_ends_as_one_process() {
    let mut dam = shipped("dam_break_2d.ron", 0.01);
    dam.physics.integrator = sluice_engine::scene::Integrator::Symplectic;
    let modern = shipped("spheric_test2_2d_modern.ron", 0.01);
    // With `run.overlap`, both sweeps split around their refresh.
    let ranks_dam = vec![(2, false), (3, true)];
    let ranks_modern = vec![(2, false), (2, true)];
    for (scene, steps, ranks) in [(&dam, 300, ranks_dam), (&modern, 250, ranks_modern)] {
        let one = one_process(scene, steps);
        let want = bits(std::slice::from_ref(&one));
        let clock = (one.state.dt.to_bits(), one.state.time.to_bits());
        for (r, overlap) in ranks {
            let mut scene = scene.clone();
            scene.run.overlap = overlap;
            let what = format!("{r} ranks, overlap {overlap}");
            let (sims, clocks) = run(&scene, r, steps);
            assert!(clocks.iter().all(|c| *c == clock), "{what}: {clocks:?}");
            assert_same(&sims, &want, &what);
            assert_pairs(&sims, &one, &what);
        }
    }
}

/// Every exclusion as (id, step, reason), by id: what a run logged, to compare.
type Logged = Vec<(u32, u64, String)>;

fn logged<'a>(sims: impl IntoIterator<Item = &'a Simulation>) -> Logged {
    let mut all: Logged = sims
        .into_iter()
        .flat_map(|s| &s.state.exclusions)
        .map(|e| (e.id, e.step, format!("{:?}", e.reason)))
        .collect();
    all.sort();
    all
}

/// Water on a floor that ends under the middle of it, in a domain that ends 5 cm
/// below: the half past the floor's end falls out of the domain, across the cut of 2
/// ranks, so particles leave while they are another rank's halo. Each is logged once,
/// by its owner, as one process logs it (`migrate` forgets what the step logged about
/// the halo), on CPU ranks and on GPU ranks, and the particles left are one process's.
#[test]
fn what_leaves_the_domain_is_logged_once_as_by_one_process() {
    let scene = parse(
        "Scene(name: \"ledge\", dimension: 2,
        domain: (min: [-0.05, -0.05], max: [0.45, 0.2]), resolution: Dp(0.01),
        bodies: [Solid(min: [-0.02, -0.02], max: [0.2, 0.0], layers: 2),
        Fluid(min: [0.0, 0.0], max: [0.4, 0.1])],
        run: (end_time: 1.0, max_excluded_fraction: 1.0))",
    );
    let mut one = simulation(&scene);
    let mut steps = 0;
    while one.state.exclusions.len() < 60 {
        one.step().unwrap();
        steps += 1;
    }
    let want = logged([&one]);
    let (sims, _) = run(&scene, 2, steps);
    assert_eq!(logged(&sims), want, "2 CPU ranks");
    assert_same(&sims, &bits(std::slice::from_ref(&one)), "2 CPU ranks");
    if gpu_opens("what_leaves_the_domain_is_logged_once_as_by_one_process") {
        let file = "dam_break_2d.ron";
        let path = common::scene_path(file);
        let mut gpu =
            sluice_systems::simulation(setup(&scene), &scene, &path, Some("gpu")).unwrap();
        for _ in 0..steps {
            gpu.step().unwrap();
        }
        gpu.sync();
        let sims: Vec<Simulation> = gpu_ranks((&scene, file), "gpu", (steps, 0))
            .into_iter()
            .map(|e| e.0)
            .collect();
        assert!(!gpu.state.exclusions.is_empty());
        assert_eq!(logged(&sims), logged([&gpu]), "2 GPU ranks");
        assert_same(&sims, &bits(std::slice::from_ref(&gpu)), "2 GPU ranks");
    }
}

/// Whether a GPU adapter opens; where none does, `test` says SKIPPED, unless
/// SLUICE_REQUIRE_GPU is set (then the test goes on, and fails).
fn gpu_opens(test: &str) -> bool {
    match sluice_engine::gpu::GpuContext::new() {
        Err(e) if std::env::var_os("SLUICE_REQUIRE_GPU").is_none() => {
            println!("SKIPPED {test}: {e}");
            false
        }
        _ => true,
    }
}

/// `scene` on 2 GPU ranks (each a thread with its own GPU context) for `steps` steps
/// with backends `spec`, then `more` steps: each rank's state, and the bytes it moved
/// between host and GPU (down, up) and held over the last `more` steps.
fn gpu_ranks(
    (scene, file): (&Scene, &str),
    spec: &str,
    (steps, more): (usize, usize),
) -> Vec<(Simulation, (u64, u64), usize)> {
    let path = common::scene_path(file);
    std::thread::scope(|s| {
        let handles: Vec<_> = Local::world(2)
            .into_iter()
            .map(|comm| {
                let path = &path;
                s.spawn(move || {
                    let world = Arc::new(comm) as Arc<dyn Comm>;
                    let how = (scene, path.as_path(), Some(spec));
                    let (mut sim, _) =
                        sluice_systems::simulation_on_ranks(setup(scene), world, None, how)
                            .unwrap();
                    assert!(sim.pipeline.needs_gpu());
                    for _ in 0..steps {
                        sim.step().unwrap();
                    }
                    let moved = |sim: &Simulation| sim.pipeline.gpu().unwrap().ctx.bytes_moved();
                    let before = moved(&sim);
                    let mut held = 0;
                    for _ in 0..more {
                        sim.step().unwrap();
                        held += sim.state.particles.len();
                    }
                    let after = moved(&sim);
                    sim.sync();
                    (sim, (after.0 - before.0, after.1 - before.1), held)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// `--backend gpu` on 2 ranks: the 2D dam break ends as one process on the GPU, bit
/// for bit, with its pairs (the twins of `interact` and `confine` leave the halo out).
/// The twins of `exchange` and `migrate` pick the halo and the leavers on the GPU, so
/// a step takes far less through the host than the host twins, which took every
/// column both ways: under a fifth of their bytes, each way. A tight balance (1%) has
/// the ranks cut again every check, through `rebalance`'s GPU twin. With the host
/// twins on GPU ranks the end is the same. Where no
/// adapter opens the test says SKIPPED, unless SLUICE_REQUIRE_GPU is set.
#[test]
fn ranks_on_the_gpu_end_as_one_process_on_the_gpu() {
    if !gpu_opens("ranks_on_the_gpu_end_as_one_process_on_the_gpu") {
        return;
    }
    let mut scene = shipped("dam_break_2d.ron", 0.02);
    scene.run.rebalance = 0.01;
    let path = common::scene_path("dam_break_2d.ron");
    let (steps, more) = (180, 20);
    let mut one = sluice_systems::simulation(setup(&scene), &scene, &path, Some("gpu")).unwrap();
    for _ in 0..steps + more {
        one.step().unwrap();
    }
    one.sync();
    let want = bits(std::slice::from_ref(&one));
    // Persistent columns: three vectors and five scalars, of 4-byte words.
    let persistent = 4 * (3 * 3 + 5);
    let mut shares = Vec::new();
    for spec in ["gpu", "gpu,exchange=cpu,migrate=cpu"] {
        let (sims, moved): (Vec<Simulation>, Vec<_>) =
            gpu_ranks((&scene, "dam_break_2d.ron"), spec, (steps, more))
                .into_iter()
                .map(|(sim, bytes, held)| (sim, (bytes, held)))
                .unzip();
        assert_same(&sims, &want, spec);
        assert_pairs(&sims, &one, spec);
        for (rank, (sim, ((down, up), held))) in sims.iter().zip(&moved).enumerate() {
            let on_gpu = |name: &str| {
                let stage = sim
                    .pipeline
                    .stages()
                    .iter()
                    .find(|s| s.system.info().name == name);
                stage.unwrap().backend == sluice_engine::Backend::Gpu
            };
            assert_eq!(on_gpu("exchange"), spec == "gpu", "{spec}: exchange");
            assert_eq!(on_gpu("migrate"), spec == "gpu", "{spec}: migrate");
            let columns = (*held * persistent) as f64;
            let share = (*down as f64 / columns, *up as f64 / columns);
            println!("{spec}: rank {rank} moved {share:.4?} (down, up) of its columns a step");
            shares.push(share);
        }
    }
    // At dp 0.02 a rank's halo is near half its particles: the twins move about a
    // tenth of what the host twins did; at the resolutions users run, less.
    for (gpu, host) in shares[..2].iter().zip(&shares[2..]) {
        assert!(
            gpu.0 < 0.2 * host.0 && gpu.1 < 0.2 * host.1,
            "{gpu:?} against {host:?}"
        );
    }
}

/// The shipped `file` at dp 0.02, and one process of it on the GPU after `steps` steps,
/// synced.
fn one_process_on_the_gpu(file: &str, steps: usize) -> (Scene, Simulation) {
    let scene = shipped(file, 0.02);
    let path = common::scene_path(file);
    let mut one = sluice_systems::simulation(setup(&scene), &scene, &path, Some("gpu")).unwrap();
    for _ in 0..steps {
        one.step().unwrap();
    }
    one.sync();
    (scene, one)
}

/// The modern 2D slice of SPHERIC Test 2 (Symplectic, whose `refresh` packs the halo's
/// half-step state on the GPU; mDBC, whose ghost offsets the GPU twins of `exchange`
/// and `migrate` carry; density diffusion) on 2 GPU ranks ends as one process on the
/// GPU, bit for bit, with its pairs, with `run.overlap` too (the shader's half sweeps),
/// and so it does with `refresh` on the host, which takes more than twice the bytes
/// down. SKIPPED as the test above.
#[test]
fn the_modern_scheme_on_gpu_ranks_ends_as_one_process_on_the_gpu() {
    if !gpu_opens("the_modern_scheme_on_gpu_ranks_ends_as_one_process_on_the_gpu") {
        return;
    }
    let (file, steps) = ("spheric_test2_2d_modern.ron", 150);
    let (scene, one) = one_process_on_the_gpu(file, steps);
    let want = bits(std::slice::from_ref(&one));
    let mut overlapped = scene.clone();
    overlapped.run.overlap = true;
    let sims: Vec<Simulation> = gpu_ranks((&overlapped, file), "gpu", (steps - 20, 20))
        .into_iter()
        .map(|(sim, _, _)| sim)
        .collect();
    assert_same(&sims, &want, "gpu, overlap");
    assert_pairs(&sims, &one, "gpu, overlap");
    let mut down = Vec::new();
    for spec in ["gpu", "gpu,refresh=cpu"] {
        let (sims, moved): (Vec<Simulation>, Vec<u64>) =
            gpu_ranks((&scene, file), spec, (steps - 20, 20))
                .into_iter()
                .map(|(sim, (down, _), _)| (sim, down))
                .unzip();
        assert_same(&sims, &want, spec);
        assert_pairs(&sims, &one, spec);
        let refresh = sims[0]
            .pipeline
            .stages()
            .iter()
            .find(|s| s.system.info().name == "refresh");
        let on_gpu = refresh.unwrap().backend == sluice_engine::Backend::Gpu;
        assert_eq!(on_gpu, spec == "gpu", "{spec}: refresh");
        println!("{spec}: {moved:?} bytes down over 20 steps");
        down.push(moved);
    }
    // The host twin takes six columns down and up on top of the halo: the GPU twin, the
    // halo alone.
    for (gpu, host) in down[0].iter().zip(&down[1]) {
        assert!(
            2 * gpu < *host,
            "{gpu} bytes down, against {host} with the host twin"
        );
    }
}

/// Gauges on 2 GPU ranks, where `probe` samples into a batch on the GPU and hands the
/// rows over when the batch is full or the host syncs (an output, the end): every row
/// reads as one process's on the GPU, as `collect` must sum each row over the ranks,
/// whenever it reaches the host. SKIPPED as the tests above.
#[test]
fn gauges_on_gpu_ranks_match_one_process_on_the_gpu() {
    if !gpu_opens("gauges_on_gpu_ranks_match_one_process_on_the_gpu") {
        return;
    }
    let (file, steps) = ("spheric_test2_2d.ron", 200);
    let (scene, one) = one_process_on_the_gpu(file, steps);
    let want = &one.state.gauges;
    assert!(want.rows.len() > 10, "{} rows", want.rows.len());
    for (rank, (sim, _, _)) in gpu_ranks((&scene, file), "gpu", (steps - 20, 20))
        .iter()
        .enumerate()
    {
        let got = &sim.state.gauges;
        assert_eq!(got.times, want.times, "rank {rank}: sample times");
        for (t, (g, w)) in got.rows.iter().zip(&want.rows).enumerate() {
            for i in 0..w.len() {
                let gap = (g[i] - w[i]).abs();
                assert!(
                    gap <= 1e-5 * w[i].abs().max(1.0),
                    "rank {rank}, {} at row {t}: {} vs {}",
                    want.names[i],
                    g[i],
                    w[i]
                );
            }
        }
    }
}
