use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

#[derive(Parser)]
#[command(name = "sluice", version, about = "Weakly compressible SPH, headless")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run a scene to its end time, writing snapshots and a run log.
    Run(RunArgs),
    /// Print the pipeline a scene assembles, without running it.
    Plan(SceneArgs),
    /// Time a scene with several thread counts: steps/s, PIPS, peak memory.
    Bench(BenchArgs),
    /// Run a scene with gauges and score them against a measured experiment.
    Validate(ValidateArgs),
}

#[derive(Args)]
pub struct ValidateArgs {
    /// The scene file (RON), with gauges named as the experiment's columns.
    pub scene: PathBuf,
    /// The measured data (the SPHERIC Test 2 .dat file).
    #[arg(long)]
    pub experiment: PathBuf,
    /// Resolutions to run, comma separated (default: the scene's).
    #[arg(long, value_delimiter = ',')]
    pub dp: Vec<f32>,
    /// The time window compared, seconds: lo,hi.
    #[arg(long, value_delimiter = ',', default_value = "0,6")]
    pub window: Vec<f64>,
    /// Simulated time to run to (default: the window's end).
    #[arg(long)]
    pub end_time: Option<f64>,
    /// Output folder (default: the scene's output folder + /validation).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Backend of each system, as for `sluice run`.
    #[arg(long)]
    pub backend: Option<String>,
    /// Score runs already in the output folder again instead of redoing them, where
    /// their scene (with its overrides) and backend are the same.
    #[arg(long)]
    pub reuse: bool,
}

/// The scene and the overrides every command takes.
#[derive(Args, Clone)]
pub struct SceneArgs {
    /// The scene file (RON).
    pub scene: PathBuf,
    /// Override the scene's resolution: initial particle spacing, metres.
    #[arg(long)]
    pub dp: Option<f32>,
    /// Backend of each system: a default, then system=backend overrides
    /// (`cpu`, `gpu`, `cpu,interact=gpu`); replaces the scene's `backend` (default: the
    /// scene's, else all on the CPU).
    #[arg(long)]
    pub backend: Option<String>,
}

/// The backends a run uses: the command line's, else the scene's, else the CPU's.
pub fn backend_spec(cli: Option<&str>, scene: &sluice_engine::scene::Scene) -> String {
    cli.or(scene.backend.as_deref()).unwrap_or("cpu").to_owned()
}

/// Sets the pipeline's backends from `backend_spec`; a bad spec is a usage error that
/// names where it came from (the option, or the scene file's `backend` field).
pub fn apply_backends(
    pipeline: &mut sluice_engine::Pipeline,
    cli: Option<&str>,
    scene: &sluice_engine::scene::Scene,
    path: &std::path::Path,
) -> Result<(), crate::CliError> {
    let spec = backend_spec(cli, scene);
    sluice_systems::apply_backends(pipeline, &spec).map_err(|e| {
        crate::CliError::Usage(match cli {
            Some(_) => format!("--backend {spec}: {e}"),
            None => format!("{}: field `backend` is \"{spec}\": {e}", path.display()),
        })
    })
}

#[derive(Args, Clone)]
pub struct RunArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Override the scene's end time, seconds.
    #[arg(long)]
    pub end_time: Option<f64>,
    /// Override the scene's output folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Write no snapshots and no run log (benchmarks).
    #[arg(long)]
    pub no_output: bool,
    /// Print the summary as one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Simulated time to run each case for, seconds.
    #[arg(long, default_value_t = 0.1)]
    pub end_time: f64,
    /// Thread counts to compare, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Write the results as JSON here as well.
    #[arg(long)]
    pub json: Option<PathBuf>,
}
