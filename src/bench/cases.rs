use std::path::Path;
use std::process::Command;

use sluice_engine::output::write_atomic;
use sluice_profiling::bench::{
    self, Case, RunSummary, fastest, header, row, scaling_svg, speedups, table,
};

use super::target::{dp_for, parse_count};
use crate::CliError;
use crate::cli::BenchArgs;
use crate::run::load_setup;

/// The pipelines of `--backend`, one bench case each (`sluice_profiling::bench`).
pub fn backend_list(spec: Option<&str>) -> Result<Vec<String>, CliError> {
    bench::backend_list(spec).map_err(CliError::Usage)
}

struct Child<'a> {
    args: &'a BenchArgs,
    backend: &'a str,
    threads: usize,
    dp: f32,
}

impl Child<'_> {
    fn run(&self, profiler: bool) -> Result<RunSummary, CliError> {
        let exe = std::env::current_exe().map_err(|e| CliError::Other(e.to_string()))?;
        let mut cmd = Command::new(&exe);
        cmd.arg("run")
            .arg(&self.args.scene.scene)
            .args(["--no-output", "--json"])
            .arg(format!("--steps={}", self.args.steps))
            .arg(format!("--warmup={}", self.args.warmup))
            .arg(format!("--backend={}", self.backend))
            .arg(format!("--dp={}", self.dp));
        if self.threads > 0 {
            cmd.arg(format!("--threads={}", self.threads));
        }
        if let Some(l) = self.args.scene.simd {
            cmd.arg(format!("--simd={l}"));
        }
        if !profiler {
            cmd.arg("--no-profiler");
        }
        let out = cmd
            .output()
            .map_err(|e| CliError::Other(format!("cannot start {}: {e}", exe.display())))?;
        if !out.status.success() {
            return Err(CliError::Other(format!(
                "the run with --backend {} and dp = {} failed: {}",
                self.backend,
                self.dp,
                String::from_utf8_lossy(&out.stderr).trim()
            )));
        }
        serde_json::from_slice(&out.stdout)
            .map_err(|e| CliError::Other(format!("unreadable run summary: {e}")))
    }
}

pub fn bench(args: &BenchArgs) -> Result<(), CliError> {
    if args.steps == 0 || args.repeat == 0 {
        return Err(CliError::Usage(
            "--steps and --repeat must be at least 1".to_owned(),
        ));
    }
    let (scene, setup) = load_setup(&args.scene)?;
    let backends = backend_list(args.scene.backend.as_deref())?;
    for b in &backends {
        let mut pipeline = sluice_systems::assemble(&setup);
        sluice_systems::apply_backends(&mut pipeline, b)
            .map_err(|e| CliError::Usage(format!("--backend {b}: {e}")))?;
    }
    let base_dp = setup.state.params.dp;
    drop(setup);
    let mut sizes: Vec<(Option<u64>, f32)> = Vec::new();
    if args.particles.is_empty() {
        sizes.push((None, base_dp));
    }
    for p in &args.particles {
        let target = parse_count(p)?;
        let (dp, _) = dp_for(&scene, &args.scene.scene, target)?;
        sizes.push((Some(target), dp));
    }
    let threads: Vec<usize> = if args.threads.is_empty() {
        vec![0]
    } else {
        args.threads.clone()
    };

    let mut cases: Vec<Case> = Vec::new();
    println!("{}", header(args.overhead));
    for &(target, dp) in &sizes {
        for backend in &backends {
            for &t in &threads {
                let child = Child {
                    args,
                    backend,
                    threads: t,
                    dp,
                };
                let mut with = Vec::new();
                let mut without = Vec::new();
                for _ in 0..args.repeat {
                    with.push(child.run(true)?);
                    if args.overhead {
                        without.push(child.run(false)?);
                    }
                }
                let best = fastest(with);
                let overhead = (!without.is_empty()).then(|| {
                    let off = fastest(without).figures.rate.steps_per_s;
                    100.0 * (off / best.figures.rate.steps_per_s - 1.0)
                });
                let case = Case::new(backend, target, args.repeat, best, overhead);
                cases.push(case);
                speedups(&mut cases);
                println!("{}", row(cases.last().expect("just pushed"), args.overhead));
            }
        }
    }
    let json = serde_json::to_string_pretty(&cases).map_err(|e| CliError::Other(e.to_string()))?;
    if let Some(path) = &args.json {
        write(path, &json)?;
    }
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Other(format!("{}: {e}", dir.display())))?;
        write(&dir.join("bench.json"), &json)?;
        write(&dir.join("bench.md"), &table(&cases, args.overhead))?;
        let svg = scaling_svg(&scene.name, &cases)
            .map_err(|e| CliError::Other(format!("cannot draw the bench chart: {e}")))?;
        write(&dir.join("bench.svg"), &svg)?;
        println!("bench: {}", dir.display());
    }
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    write_atomic(path, |w| w.write_all(text.as_bytes()))
        .map_err(|e| CliError::Other(format!("{}: {e}", path.display())))
}
