//! A runnable simulation from a built scene and a backend spec: the pipeline the scene
//! assembles, each stage on the backend the spec gives it, and a GPU where any needs
//! one (checked to hold the scene before a step runs).

use std::path::Path;

use sluice_engine::Simulation;
use sluice_engine::driver::RunError;
use sluice_engine::gpu::{GpuColumns, GpuContext};
use sluice_engine::scene::{Scene, Setup};

use crate::assemble::{apply_backends, assemble};

/// The backends a run uses: the caller's (a command line's `--backend`), else the
/// scene's, else the CPU's.
pub fn backend_spec(chosen: Option<&str>, scene: &Scene) -> String {
    chosen
        .or(scene.backend.as_deref())
        .unwrap_or("cpu")
        .to_owned()
}

/// Sets the pipeline's backends from `backend_spec`; a bad spec is an input error that
/// names where it came from (the `--backend` option, or the scene file's field).
pub fn apply_backend_spec(
    pipeline: &mut sluice_engine::Pipeline,
    chosen: Option<&str>,
    scene: &Scene,
    path: &Path,
) -> Result<(), RunError> {
    let spec = backend_spec(chosen, scene);
    apply_backends(pipeline, &spec).map_err(|e| {
        RunError::Input(match chosen {
            Some(_) => format!("--backend {spec}: {e}"),
            None => format!("{}: field `backend` is \"{spec}\": {e}", path.display()),
        })
    })
}

/// The scene's simulation on the backends `chosen` (or the scene) asks for.
/// An adapter that shares the host's memory (software, integrated) takes what a GPU
/// run needs from the same memory the host columns are in: it must fit what is left.
/// wgpu 30 cannot tell how much memory a discrete GPU has free (gfx-rs/wgpu#2447), so
/// there only the adapter's buffer limits are checked (`check_fits`), and an
/// allocation that fails ends the run as a GPU fault, with its checkpoint whole.
fn shared_memory_fits(gpu: &GpuContext, particles: usize) -> Result<(), RunError> {
    use sluice_engine::scene::memory;
    use wgpu::DeviceType::{Cpu, IntegratedGpu};
    if !matches!(gpu.info.device_type, Cpu | IntegratedGpu) {
        return Ok(());
    }
    match memory::gpu_fits_shared(particles, &memory::limits()) {
        Ok(_) => Ok(()),
        Err((need, tight)) => Err(RunError::Input(format!(
            "{particles} particles on the GPU adapter {} ({:?}, which shares the host's \
             memory) need about {:.2} GB more, and {} allows {:.2} GB: use a coarser dp, \
             or --backend cpu",
            gpu.info.name,
            gpu.info.device_type,
            need as f64 / 1e9,
            tight.what,
            tight.bytes as f64 / 1e9
        ))),
    }
}

pub fn simulation(
    setup: Setup,
    scene: &Scene,
    path: &Path,
    chosen: Option<&str>,
) -> Result<Simulation, RunError> {
    let mut pipeline = assemble(&setup);
    pipeline.check_order().map_err(RunError::Other)?;
    apply_backend_spec(&mut pipeline, chosen, scene, path)?;
    if pipeline.needs_gpu() {
        let gpu = GpuContext::new().map_err(|e| RunError::Other(e.to_string()))?;
        let particles = setup.fluid + setup.boundary;
        gpu.check_fits(particles, setup.state.grid.nkeys() as usize)
            .map_err(|e| RunError::Other(e.to_string()))?;
        shared_memory_fits(&gpu, particles)?;
        pipeline.set_gpu(GpuColumns::new(gpu));
    }
    Ok(Simulation {
        state: setup.state,
        pipeline,
    })
}

/// One rank's part of the scene, as a simulation whose pipeline exchanges what crosses
/// its cuts (`assemble_distributed`), on the backends `chosen` (or the scene) asks for:
/// the comm systems without a GPU twin stay on the host, and a rank with GPU stages opens the GPU of its
/// local rank. With what is left of a restart to apply: a restart puts `checkpoint`
/// into the whole scene first and cuts that, so the checkpoint may come from any
/// number of ranks, or from one process.
pub fn simulation_on_ranks(
    mut setup: Setup,
    world: std::sync::Arc<dyn sluice_engine::comm::Comm>,
    checkpoint: Option<sluice_engine::output::Checkpoint>,
    (scene, path, chosen): (&Scene, &Path, Option<&str>),
) -> Result<(Simulation, Option<sluice_engine::driver::Resume>), RunError> {
    use sluice_engine::driver::{Resume, restore};
    let resume = match checkpoint {
        Some(c) => Some(Resume::Restored(restore(&mut setup.state, c)?)),
        None => None,
    };
    let (ranks, local) = (world.size(), world.local_rank());
    let link = crate::link::partition(&mut setup, world)
        .map_err(|e| RunError::Input(format!("{ranks} ranks: {e}")))?;
    let mut pipeline = crate::assemble_distributed(&setup, link);
    apply_backend_spec(&mut pipeline, chosen, scene, path)?;
    if pipeline.needs_gpu() {
        let gpu = GpuContext::for_rank(local).map_err(|e| RunError::Other(e.to_string()))?;
        gpu.check_fits(
            setup.state.particles.len(),
            setup.state.grid.nkeys() as usize,
        )
        .map_err(|e| RunError::Other(e.to_string()))?;
        shared_memory_fits(&gpu, setup.state.particles.len())?;
        pipeline.set_gpu(GpuColumns::new(gpu));
    }
    let sim = Simulation {
        state: setup.state,
        pipeline,
    };
    Ok((sim, resume))
}
