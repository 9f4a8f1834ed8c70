//! A long run as a user's job makes it (snapshots, gauges, checkpoints and the run log
//! at the scene's output interval), watched every so many steps: resident memory, the
//! fluid's energy and particle count as the stress suite measures them, and what the
//! outputs cost and weigh. A run that holds something per step, or an output that
//! copies the run so far, shows here as a column that grows.
//!
//! `cargo run --release --example soak -- --steps 1000000 --every 10000 --out soak`
//! (`scenes/spheric_test2_2d.ron` unless `--scene` names another). Each sample is a
//! line on stdout and a row of `soak.csv` in the run's folder.

use std::error::Error;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;
use sluice_engine::Simulation;
use sluice_engine::driver::{self, Observer, Options, Origin, RunError};
use sluice_engine::output::write_atomic;
use sluice_engine::scene::{self, Resolution};
use sluice_profiling::Profile;

#[derive(Parser)]
pub struct Args {
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spheric_test2_2d.ron"))]
    pub scene: PathBuf,
    #[arg(long, default_value_t = 1_000_000)]
    pub steps: u64,
    /// Steps between samples.
    #[arg(long, default_value_t = 10_000)]
    pub every: u64,
    /// The run's folder (soak.csv goes beside its files).
    #[arg(long, default_value = "soak")]
    pub out: PathBuf,
    /// Another resolution than the scene's.
    #[arg(long)]
    pub dp: Option<f32>,
    /// Another share of the fluid that may be excluded before the run fails than the
    /// scene's (`run.max_excluded_fraction`): one-layer walls leak over a long run.
    #[arg(long)]
    pub max_excluded: Option<f64>,
}

/// One sample of the run.
#[derive(Clone, Debug)]
pub struct Line {
    pub step: u64,
    pub time: f64,
    pub wall_s: f64,
    pub rss_bytes: u64,
    /// The fluid's kinetic and potential energy (J, or J/m in 2D).
    pub kinetic: f64,
    pub potential: f64,
    pub fluid: usize,
    pub excluded: usize,
    /// Outputs written since the last sample, and their mean wall time.
    pub outputs: u64,
    pub output_ms: f64,
    /// The files that grow or are rewritten at each output.
    pub gauges_bytes: u64,
    pub log_bytes: u64,
    pub checkpoint_bytes: u64,
}

impl Line {
    const HEADER: &str = "step,time,wall_s,rss_mb,kinetic,potential,fluid,excluded,outputs,\
                          output_ms,gauges_bytes,log_bytes,checkpoint_bytes";

    fn csv(&self) -> String {
        format!(
            "{},{:.6},{:.1},{:.2},{:.6e},{:.6e},{},{},{},{:.3},{},{},{}",
            self.step,
            self.time,
            self.wall_s,
            self.rss_bytes as f64 / 1e6,
            self.kinetic,
            self.potential,
            self.fluid,
            self.excluded,
            self.outputs,
            self.output_ms,
            self.gauges_bytes,
            self.log_bytes,
            self.checkpoint_bytes
        )
    }
}

/// The resident set of this process now (Linux; 0 elsewhere).
fn resident() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))
        .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok());
    kib.unwrap_or(0) * 1024
}

fn size(path: &Path) -> u64 {
    std::fs::metadata(path).map_or(0, |m| m.len())
}

struct Watch {
    every: u64,
    dir: PathBuf,
    profile: Profile,
    began: Instant,
    /// The output span's count and seconds at the last sample.
    written: (u64, f64),
    lines: Vec<Line>,
}

impl Watch {
    fn output_span(&self) -> (u64, f64) {
        let rows = self.profile.rows();
        let write = rows.iter().find(|r| r.name == "write");
        write.map_or((0, 0.0), |r| (r.count, r.total.as_secs_f64()))
    }
}

impl Observer for Watch {
    fn after_step(&mut self, sim: &mut Simulation, _began: f64) -> Result<(), RunError> {
        if !sim.state.step.is_multiple_of(self.every) {
            return Ok(());
        }
        sim.sync();
        let s = &sim.state;
        let fluid = sluice_systems::stress::sample(s);
        let (count, seconds) = self.output_span();
        let outputs = count - self.written.0;
        let output_ms = match outputs {
            0 => 0.0,
            n => (seconds - self.written.1) * 1e3 / n as f64,
        };
        self.written = (count, seconds);
        let line = Line {
            step: s.step,
            time: s.time,
            wall_s: self.began.elapsed().as_secs_f64(),
            rss_bytes: resident(),
            kinetic: fluid.kinetic,
            potential: fluid.potential,
            fluid: fluid.fluid,
            excluded: s.exclusions.len(),
            outputs,
            output_ms,
            gauges_bytes: size(&self.dir.join(driver::GAUGES)),
            log_bytes: size(&self.dir.join("run.log")),
            checkpoint_bytes: size(&self.dir.join("checkpoint.bin")),
        };
        println!("{}", line.csv());
        self.lines.push(line);
        let path = self.dir.join("soak.csv");
        write_atomic(&path, |w| {
            writeln!(w, "{}", Line::HEADER)?;
            self.lines
                .iter()
                .try_for_each(|l| writeln!(w, "{}", l.csv()))
        })
        .map_err(RunError::io(&path))
    }
}

/// Runs the soak `args` describe; its samples.
pub fn soak(args: &Args) -> Result<Vec<Line>, Box<dyn Error>> {
    let mut scene = scene::load(&args.scene)?;
    if let Some(dp) = args.dp {
        scene.resolution = Resolution::Dp(dp);
    }
    if let Some(share) = args.max_excluded {
        scene.run.max_excluded_fraction = share;
    }
    // The step count ends the run, not the scene's end time (far enough, and within
    // the scene loader's bound on the snapshot count).
    scene.run.end_time = scene.run.end_time.max(1e4);
    let setup = scene::build(&scene, &args.scene)?;
    let origin = Origin::new(&scene, &args.scene, &setup);
    let sim = sluice_systems::simulation(setup, &scene, &args.scene, None)?;
    let options = Options {
        snapshots: true,
        steps: Some(args.steps),
        overwrite: true,
        ..Options::records(Some(args.out.clone()))
    };
    let mut watch = Watch {
        every: args.every.max(1),
        dir: args.out.clone(),
        profile: driver::install_profiler(),
        began: Instant::now(),
        written: (0, 0.0),
        lines: Vec::new(),
    };
    println!("{}", Line::HEADER);
    driver::simulate(origin, sim, options, &mut [&mut watch])?;
    Ok(watch.lines)
}

pub fn main() -> Result<(), Box<dyn Error>> {
    let lines = soak(&Args::parse())?;
    let after: Vec<&Line> = lines.iter().filter(|l| l.time >= 1.0).collect();
    if let (Some(lo), Some(hi)) = (
        after.iter().map(|l| l.rss_bytes).min(),
        after.iter().map(|l| l.rss_bytes).max(),
    ) {
        println!(
            "resident memory after t = 1 s: {:.1} to {:.1} MB over {} samples",
            lo as f64 / 1e6,
            hi as f64 / 1e6,
            after.len()
        );
    }
    Ok(())
}
