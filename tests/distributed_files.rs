//! The files of a distributed run (its ranks as threads, `comm::Local`): each rank's
//! snapshot piece and checkpoint piece, rank 0's `.pvtp`, collection and manifest. The
//! pieces together hold the one-process run's particles bit for bit, and a restart
//! from them on another rank count, or in one process, ends as the run that was never
//! stopped.

mod scratch;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use scratch::Scratch;
use sluice_engine::comm::{Comm, Local};
use sluice_engine::driver::{self, Options, Origin, Resume};
use sluice_engine::output::{Checkpoint, read_collection};
use sluice_engine::scene::{self, Resolution, Scene, Setup};
use vtkio::model::{Attribute, DataSet, Piece};

/// (id, position bits) of every particle, by id.
type Bits = Vec<(u32, [u32; 3])>;

fn scene_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break_2d.ron")
}

/// The shipped 2D dam break at dp 0.02, to `end_time`.
fn scene(end_time: f64) -> Scene {
    let mut s = scene::load(&scene_path()).expect("the shipped scene parses");
    s.resolution = Resolution::Dp(0.02);
    s.run.end_time = end_time;
    s
}

fn setup(scene: &Scene) -> Setup {
    scene::build(scene, &scene_path()).expect("the scene builds")
}

fn options(out: &Path, resume: Option<Resume>) -> Options {
    Options {
        output: Some(out.to_owned()),
        snapshots: true,
        resume,
        ..Options::records(None)
    }
}

/// `scene` in one process into `out`, from `out`'s checkpoint where `restart`.
fn one_process(scene: &Scene, out: &Path, restart: bool) {
    let path = scene_path();
    let setup = setup(scene);
    let origin = Origin::new(scene, &path, &setup);
    let resume = restart.then(|| {
        Resume::from(driver::load_checkpoint(out, scene, &path).expect("the checkpoint loads"))
    });
    let sim = sluice_systems::simulation(setup, scene, &path, None).unwrap();
    driver::simulate(origin, sim, options(out, resume), &mut []).expect("the run ends");
}

/// `scene` on `ranks` ranks into `out`, from `out`'s checkpoint where `restart`.
fn on_ranks(scene: &Scene, ranks: usize, out: &Path, restart: bool) {
    let path = scene_path();
    std::thread::scope(|s| {
        for comm in Local::world(ranks) {
            let path = &path;
            s.spawn(move || {
                let world = Arc::new(comm) as Arc<dyn Comm>;
                let setup = setup(scene);
                let origin = Origin::new(scene, path, &setup);
                let checkpoint =
                    restart.then(|| driver::load_checkpoint(out, scene, path).expect("it loads"));
                let how = (scene, path.as_path(), None);
                let (sim, resume) =
                    sluice_systems::simulation_on_ranks(setup, world.clone(), checkpoint, how)
                        .unwrap();
                let options = Options {
                    world: Some(world),
                    ..options(out, resume)
                };
                driver::simulate(origin, sim, options, &mut []).expect("the rank's run ends");
            });
        }
    });
}

fn checkpoint_bits(dir: &Path) -> (u64, Bits) {
    let c = Checkpoint::read(&dir.join("checkpoint.bin")).expect("the checkpoint reads");
    let p = &c.particles;
    let mut bits: Bits = (0..p.len())
        .map(|i| (p.id[i], p.pos[i].to_array().map(f32::to_bits)))
        .collect();
    bits.sort_by_key(|b| b.0);
    (c.header.step, bits)
}

/// The particles of a snapshot file (`.vtp`, or `.pvtp` with its pieces).
fn snapshot_bits(path: &Path) -> Bits {
    let mut vtk = vtkio::Vtk::import(path).expect("the snapshot reads");
    vtk.load_all_pieces().expect("its pieces load");
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("{}: a snapshot is poly data", path.display());
    };
    let mut bits = Bits::new();
    for piece in pieces {
        let Piece::Inline(piece) = piece else {
            panic!("{}: every piece is loaded", path.display());
        };
        let points: Vec<f32> = piece.points.clone().into_vec().expect("f32 points");
        let ids = piece.data.point.iter().find_map(|a| match a {
            Attribute::DataArray(d) if d.name == "id" => d.data.clone().cast_into::<u32>(),
            _ => None,
        });
        let ids = ids.expect("an id array");
        bits.extend(
            ids.iter()
                .zip(points.chunks(3))
                .map(|(&id, x)| (id, [x[0].to_bits(), x[1].to_bits(), x[2].to_bits()])),
        );
    }
    bits.sort_by_key(|b| b.0);
    bits
}

#[test]
fn the_pieces_of_two_ranks_hold_the_one_process_run() {
    let dir = Scratch::new("distributed_files", "pieces");
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    let scene = scene(0.2);
    one_process(&scene, &one, false);
    on_ranks(&scene, 2, &two, false);

    let a = read_collection(&one.join("snapshots.pvd")).unwrap();
    let b = read_collection(&two.join("snapshots.pvd")).unwrap();
    assert_eq!(a.len(), b.len(), "snapshots");
    assert!(a.len() >= 10, "{} snapshots", a.len());
    for (a, b) in a.iter().zip(&b) {
        assert_eq!(a.time.to_bits(), b.time.to_bits());
        assert!(b.file.ends_with(".pvtp"), "{}", b.file);
        let (x, y) = (
            snapshot_bits(&one.join(&a.file)),
            snapshot_bits(&two.join(&b.file)),
        );
        assert!(!x.is_empty());
        assert_eq!(x, y, "{} against {}", a.file, b.file);
    }

    assert_eq!(checkpoint_bits(&one), checkpoint_bits(&two));
    // Only the manifest's step keeps its pieces: one per rank.
    let steps: Vec<_> = std::fs::read_dir(two.join("checkpoint_pieces"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(steps.len(), 1, "{steps:?}");
    assert_eq!(std::fs::read_dir(&steps[0]).unwrap().count(), 2);
}

/// Stopped at 0.2 s on 2 ranks, gone on with to 0.35 s on 3 ranks and in one process:
/// both end as the one-process run that never stopped, and the snapshots go on being
/// numbered where they were.
#[test]
fn a_restart_on_another_rank_count_ends_as_the_run_never_stopped() {
    let dir = Scratch::new("distributed_files", "restart");
    let path = |name: &str| dir.path().join(name);
    one_process(&scene(0.35), &path("whole"), false);
    on_ranks(&scene(0.2), 2, &path("three"), false);
    let copy = |to: &str| {
        let status = std::process::Command::new("cp")
            .arg("-r")
            .arg(path("three"))
            .arg(path(to))
            .status()
            .unwrap();
        assert!(status.success());
    };
    copy("one");
    on_ranks(&scene(0.35), 3, &path("three"), true);
    one_process(&scene(0.35), &path("one"), true);

    let want = checkpoint_bits(&path("whole"));
    assert_eq!(
        checkpoint_bits(&path("three")),
        want,
        "restarted on 3 ranks"
    );
    assert_eq!(
        checkpoint_bits(&path("one")),
        want,
        "restarted in one process"
    );
    let count = |d: &str| {
        read_collection(&path(d).join("snapshots.pvd"))
            .unwrap()
            .len()
    };
    assert_eq!(count("three"), count("whole"));
    let log = std::fs::read_to_string(path("three").join("run.log")).unwrap();
    assert!(log.contains("restart from the checkpoint"), "{log}");
}
