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
    /// Print the pipeline a scene assembles, without running it; with `--ranks N`, the
    /// domain decomposition an MPI run over N ranks would use.
    Plan(PlanArgs),
    /// Time a scene at several particle counts, pipelines and thread counts: steps/s,
    /// PIPS, speed-up over the CPU, peak memory. `--backend cpu,gpu,gpu,interact=cpu`
    /// lists pipelines (an override belongs to the default before it).
    Bench(BenchArgs),
    /// Run a scene with gauges and score them against a measured experiment.
    Validate(ValidateArgs),
    /// Compare two profiles (`sluice run --profile`): per-system ratios, B over A.
    ProfileDiff(DiffArgs),
    /// Run the stability suite: every case of a manifest, each against its expected
    /// outcome (exit status 1 if any differs).
    Stress(StressArgs),
}

#[derive(Args)]
pub struct StressArgs {
    /// The suite's manifest (RON); scene paths in it are relative to its folder.
    #[arg(long, default_value = "scenes/stress/suite.ron")]
    pub manifest: PathBuf,
    /// Run each case at its full size instead of its CI size.
    #[arg(long)]
    pub full: bool,
    /// Backend of each system, as for `sluice run`; replaces every case scene's own.
    #[arg(long)]
    pub backend: Option<String>,
    /// Write report.md, report.json and each case's energy.csv (and the files of the
    /// cases that write snapshots) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only these cases, comma separated (a check across cases runs only if all of
    /// its cases do).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

#[derive(Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Show how `mpirun -np N` would cut the domain: slab bounds, particles and halo
    /// per rank, and where the cost model says slabs stop paying.
    #[arg(long)]
    pub ranks: Option<usize>,
}

#[derive(Args)]
pub struct DiffArgs {
    /// The reference profile.json.
    pub a: PathBuf,
    /// The profile.json compared with it.
    pub b: PathBuf,
}

#[derive(Args)]
pub struct ValidateArgs {
    /// The scene files (RON), with gauges named as the experiment's columns: several
    /// (one per scheme, say) are run at the same resolutions and compared in one table.
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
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
    /// Output folder (default: the first scene's output folder + /validation). With
    /// several scenes each one's runs go in a folder named after it.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Backend of each system, as for `sluice run`; several pipelines, as for `sluice
    /// bench` (`cpu,gpu,gpu,interact=cpu`), run every resolution on each and compare
    /// them in one table.
    #[arg(long)]
    pub backend: Option<String>,
    /// Score runs already in the output folder again instead of redoing them, where
    /// their scene (with its overrides) and backend are the same.
    #[arg(long)]
    pub reuse: bool,
    /// Go on from the checkpoint of a run that stopped before its end (killed, or out
    /// of time) instead of starting it again, where its scene is the same.
    #[arg(long)]
    pub resume: bool,
    /// The lane width of the CPU pair loops, as for `sluice run`.
    #[arg(long)]
    pub simd: Option<sluice_engine::Lanes>,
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
    /// The lane width of the CPU pair loops: `scalar` (the reference loop), `avx2` (8
    /// lanes) or `avx512` (16); default: the widest this CPU has. Results depend on it,
    /// so a run that must reproduce another in every bit names it.
    #[arg(long)]
    pub simd: Option<sluice_engine::Lanes>,
}

/// Sets the pipeline's backends from the option, else the scene's `backend` field.
pub fn apply_backends(
    pipeline: &mut sluice_engine::Pipeline,
    cli: Option<&str>,
    scene: &sluice_engine::scene::Scene,
    path: &std::path::Path,
) -> Result<(), crate::CliError> {
    Ok(sluice_systems::apply_backend_spec(
        pipeline, cli, scene, path,
    )?)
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
    /// Run into a folder that holds another scene's output, removing that output first.
    #[arg(long)]
    pub overwrite: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Under mpirun, interact the interior while the halo's refresh before each sweep
    /// travels (sets the scene's `run.overlap`).
    #[arg(long)]
    pub overlap: bool,
    /// Write no snapshots and no run log (benchmarks).
    #[arg(long)]
    pub no_output: bool,
    /// Print the summary as one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write a profile of the run here: profile.json, profile.md, breakdown.svg,
    /// systems.svg and a Chrome trace (trace.json).
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// Steps the Chrome trace keeps, from the first timed step.
    #[arg(long, default_value_t = 200)]
    pub trace_steps: u64,
    /// Run this many timed steps instead of to the end time.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Steps run before timing starts (their time, pairs and profile are dropped).
    #[arg(long, default_value_t = 0)]
    pub warmup: u64,
    /// Continue the earlier run whose output folder this is, from its last complete
    /// snapshot (its checkpoint.bin), writing on into that folder (or --out); or from
    /// one of the checkpoints kept in it (`run.keep_checkpoints`), named as a file.
    #[arg(long)]
    pub restart: Option<PathBuf>,
    /// Install no profiling layer (to measure what the layer costs).
    #[arg(long, hide = true)]
    pub no_profiler: bool,
}

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Particle counts to reach by choosing dp, comma separated (`10k,100k,1M`;
    /// default: the scene's resolution).
    #[arg(long, value_delimiter = ',')]
    pub particles: Vec<String>,
    /// Timed steps of each case.
    #[arg(long, default_value_t = 20)]
    pub steps: u64,
    /// Steps run before timing starts.
    #[arg(long, default_value_t = 3)]
    pub warmup: u64,
    /// Thread counts to compare, comma separated (default: all cores).
    #[arg(long, value_delimiter = ',')]
    pub threads: Vec<usize>,
    /// Runs of each case; the fastest counts.
    #[arg(long, default_value_t = 1)]
    pub repeat: u32,
    /// Also run each case without the profiling layer and report what it costs.
    #[arg(long)]
    pub overhead: bool,
    /// Write bench.json, bench.md and bench.svg here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the results as JSON here as well.
    #[arg(long)]
    pub json: Option<PathBuf>,
}
