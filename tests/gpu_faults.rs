//! A GPU that fails under a run: the device lost mid-run (here `Device::destroy`, which
//! is what a driver reset or an unplugged card does to wgpu) ends the run with the
//! fault named, writes nothing from the lost device, and leaves the last checkpoint
//! whole; the checkpoint does not depend on the backend, so the run goes on from it
//! on the CPU. A CPU checkpoint goes on on the GPU just as well.

use std::path::Path;

use sluice_engine::driver::{self, Finished, Observer, Options, Origin, RunError};
use sluice_engine::output::Checkpoint;
use sluice_engine::scene::{self, Resolution};
use sluice_engine::{Simulation, StepError};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dam_break_2d.ron");

/// Destroys the GPU device after step `at`.
struct LoseTheDevice {
    at: u64,
}

impl Observer for LoseTheDevice {
    fn after_step(&mut self, sim: &mut Simulation, _began: f64) -> Result<(), RunError> {
        if sim.state.step == self.at
            && let Some(gpu) = sim.pipeline.gpu()
        {
            gpu.ctx.device.destroy();
        }
        Ok(())
    }
}

/// The dam break at dp 0.02 on `backend` to `end` seconds into `out` (going on from
/// its checkpoint if `restart`), `watch` seeing every step. None where there is no GPU
/// adapter and none is required.
fn run(
    backend: &str,
    end: f64,
    out: &Path,
    restart: bool,
    watch: &mut [&mut dyn Observer],
) -> Option<Result<Finished, RunError>> {
    let path = Path::new(SCENE);
    let mut scene = scene::load(path).unwrap();
    scene.resolution = Resolution::Dp(0.02);
    scene.run.end_time = end;
    let setup = scene::build(&scene, path).unwrap();
    let origin = Origin::new(&scene, path, &setup);
    let sim = match sluice_systems::simulation(setup, &scene, path, Some(backend)) {
        Err(e) if e.to_string().contains("no GPU adapter") => {
            assert!(std::env::var_os("SLUICE_REQUIRE_GPU").is_none(), "{e}");
            println!("SKIPPED: {e}");
            return None;
        }
        sim => sim.unwrap(),
    };
    let mut options = Options {
        snapshots: true,
        ..Options::records(Some(out.to_owned()))
    };
    if restart {
        options.resume = Some(driver::load_checkpoint(out, &scene, path).unwrap().into());
    }
    Some(driver::simulate(origin, sim, options, watch))
}

/// The largest gap in position (m) and density (kg/m^3) between two checkpoints of the
/// same particles.
fn gaps(a: &Path, b: &Path) -> (f32, f32) {
    let a = Checkpoint::read(&a.join("checkpoint.bin")).unwrap();
    let b = Checkpoint::read(&b.join("checkpoint.bin")).unwrap();
    // The backends' dt differ in the last bits, so their last steps end apart by far
    // less than a step.
    assert!(
        (a.header.time - b.header.time).abs() < 1e-5,
        "{} s, {} s",
        a.header.time,
        b.header.time
    );
    assert_eq!(
        a.particles.id, b.particles.id,
        "the same particles in the same order"
    );
    let (pa, pb) = (&a.particles, &b.particles);
    let pos = pa.pos.iter().zip(&pb.pos).map(|(x, y)| (*x - *y).length());
    let rho = pa.rho.iter().zip(&pb.rho).map(|(x, y)| (x - y).abs());
    (pos.fold(0.0, f32::max), rho.fold(0.0, f32::max))
}

#[test]
fn a_lost_device_ends_the_run_with_its_checkpoint_whole_and_the_cpu_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let (cpu, lost) = (dir.path().join("cpu"), dir.path().join("lost"));
    let mut lose = LoseTheDevice { at: 150 };
    let Some(failed) = run("gpu", 0.1, &lost, false, &mut [&mut lose]) else {
        return;
    };
    let error = failed.err().expect("the run fails with the device");
    let RunError::Step(StepError::Device { step, message, .. }) = &error else {
        panic!("another error: {error}");
    };
    assert_eq!(*step, 150, "the step after the loss (the 151st): {error}");
    assert!(message.contains("lost"), "{error}");
    assert!(error.to_string().contains("--backend cpu"), "{error}");
    let kept = Checkpoint::read(&lost.join("checkpoint.bin")).expect("the checkpoint is whole");
    assert!(
        kept.header.step > 0 && kept.header.step <= 150,
        "{}",
        kept.header.step
    );
    assert!(
        kept.particles.rho.iter().all(|&r| r > 900.0),
        "no density of the lost device's zeros"
    );

    run("cpu", 0.1, &cpu, false, &mut []).unwrap().unwrap();
    run("cpu", 0.1, &lost, true, &mut []).unwrap().unwrap();
    let (pos, rho) = gaps(&cpu, &lost);
    assert!(
        pos < 1e-4 && rho < 0.1,
        "{pos} m, {rho} kg/m^3 from the CPU run"
    );
}

#[test]
fn a_cpu_checkpoint_goes_on_on_the_gpu_within_the_parity_bound() {
    let dir = tempfile::tempdir().unwrap();
    let (cpu, moved) = (dir.path().join("cpu"), dir.path().join("moved"));
    run("cpu", 0.1, &cpu, false, &mut []).unwrap().unwrap();
    run("cpu", 0.04, &moved, false, &mut []).unwrap().unwrap();
    let Some(gpu) = run("gpu", 0.1, &moved, true, &mut []) else {
        return;
    };
    gpu.unwrap();
    let (pos, rho) = gaps(&cpu, &moved);
    assert!(
        pos < 1e-4 && rho < 0.1,
        "{pos} m, {rho} kg/m^3 from the CPU run"
    );
}
