//! A signal to a distributed run (its ranks as threads, `comm::Local`): under `mpirun`
//! a SIGTERM reaches every rank, each at its own point of a step. The ranks agree on
//! the step to stop at, write their checkpoint pieces and rank 0 the manifest, and a
//! restart from it ends as the run that was never stopped. A binary of its own: the
//! request is the process's, and would stop any other test's run beside it.

mod scratch;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use scratch::Scratch;
use sluice_engine::comm::{Comm, Local};
use sluice_engine::driver::{self, Options, Origin};
use sluice_engine::output::Checkpoint;
use sluice_engine::scene::{self, Resolution, Scene};

fn scene_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break_2d.ron")
}

fn scene() -> Scene {
    let mut s = scene::load(&scene_path()).expect("the shipped scene parses");
    s.resolution = Resolution::Dp(0.01);
    s.run.end_time = 0.3;
    s
}

/// The scene on `ranks` ranks into `out` (from its checkpoint where `restart`); the
/// signal each rank stopped for.
fn on_ranks(ranks: usize, out: &Path, restart: bool) -> Vec<Option<usize>> {
    let (scene, path) = (scene(), scene_path());
    std::thread::scope(|s| {
        let handles: Vec<_> = Local::world(ranks)
            .into_iter()
            .map(|comm| {
                let (scene, path) = (&scene, &path);
                s.spawn(move || {
                    let world = Arc::new(comm) as Arc<dyn Comm>;
                    let setup = scene::build(scene, path).unwrap();
                    let origin = Origin::new(scene, path, &setup);
                    let checkpoint =
                        restart.then(|| driver::load_checkpoint(out, scene, path).unwrap());
                    let how = (scene, path.as_path(), None);
                    let (sim, resume) =
                        sluice_systems::simulation_on_ranks(setup, world.clone(), checkpoint, how)
                            .unwrap();
                    let options = Options {
                        output: Some(out.to_owned()),
                        resume,
                        world: Some(world),
                        ..Options::records(None)
                    };
                    let done = driver::simulate(origin, sim, options, &mut []).unwrap();
                    done.interrupted
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

fn bits(dir: &Path) -> (u64, Vec<(u32, [u32; 3])>) {
    let c = Checkpoint::read(&dir.join("checkpoint.bin")).expect("a whole checkpoint");
    let p = &c.particles;
    let mut b: Vec<_> = (0..p.len())
        .map(|i| (p.id[i], p.pos[i].to_array().map(f32::to_bits)))
        .collect();
    b.sort_by_key(|x| x.0);
    (c.header.step, b)
}

#[test]
fn a_signal_stops_every_rank_at_one_step_and_the_run_goes_on_from_there() {
    let dir = Scratch::new("distributed_signal", "sigterm");
    let (whole, stopped) = (dir.path().join("whole"), dir.path().join("stopped"));
    on_ranks(1, &whole, false);

    let requests = driver::interrupt_requests();
    let signals = std::thread::scope(|s| {
        let (log, requests) = (stopped.join("run.log"), &requests);
        s.spawn(move || {
            let start = Instant::now();
            let outputs = |t: String| t.lines().filter(|l| l.starts_with("t = ")).count();
            while std::fs::read_to_string(&log).map_or(0, outputs) < 4 {
                assert!(start.elapsed() < Duration::from_secs(120));
                std::thread::sleep(Duration::from_millis(2));
            }
            requests.store(15, Ordering::Relaxed);
        });
        on_ranks(3, &stopped, false)
    });
    assert_eq!(signals, vec![Some(15); 3]);
    requests.store(0, Ordering::Relaxed);
    let (at, _) = bits(&stopped);
    let (end, want) = bits(&whole);
    assert!(at < end, "stopped at step {at}, the run ends at {end}");

    assert_eq!(on_ranks(2, &stopped, true), vec![None; 2]);
    assert_eq!(bits(&stopped), (end, want));
}
