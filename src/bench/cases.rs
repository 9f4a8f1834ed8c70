use std::fmt::Write;
use std::path::Path;
use std::process::Command;

use serde::{Deserialize, Serialize};
use sluice_engine::output::write_atomic;

use super::target::{dp_for, parse_count};
use crate::CliError;
use crate::cli::BenchArgs;
use crate::run::load_setup;

/// One benchmarked combination: a particle count, a pipeline and a thread count.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Case {
    pub backend: String,
    pub threads: usize,
    /// The count asked for, if any; `particles` is what the chosen dp gave.
    pub target: Option<u64>,
    pub particles: u64,
    pub dp: f32,
    pub steps: u64,
    pub warmup_steps: u64,
    /// Runs of the case; the figures are the fastest run's.
    pub runs: u32,
    pub wall_s: f64,
    pub steps_per_s: f64,
    pub pips: f64,
    pub pairs_per_step: f64,
    pub peak_rss_bytes: Option<u64>,
    pub bytes_per_particle: Option<f64>,
    /// steps/s over the `cpu` pipeline's at the same count and threads.
    pub speedup_vs_cpu: Option<f64>,
    /// What the profiling layer costs: steps/s without it over steps/s with it, less
    /// one, in percent (the fastest run of each).
    pub profiler_overhead_pct: Option<f64>,
}

/// Splits `cpu,gpu,gpu,interact=cpu` into pipelines: an override (`system=backend`)
/// belongs to the default before it, so `gpu,interact=cpu` stays one pipeline.
pub fn backend_list(spec: Option<&str>) -> Result<Vec<String>, CliError> {
    let Some(spec) = spec else {
        return Ok(vec!["cpu".to_owned()]);
    };
    let mut out: Vec<String> = Vec::new();
    for token in spec.split(',').map(str::trim) {
        if token.contains('=') {
            let Some(last) = out.last_mut() else {
                return Err(CliError::Usage(format!(
                    "--backend {spec}: the override `{token}` comes before any default \
                     (expected e.g. `gpu,{token}`)"
                )));
            };
            last.push(',');
            last.push_str(token);
        } else {
            out.push(token.to_owned());
        }
    }
    Ok(out)
}

/// The summary fields a case reads from its child's `--json` line.
#[derive(Deserialize)]
struct RunSummary {
    fluid: u64,
    boundary: u64,
    dp: f32,
    threads: usize,
    steps: u64,
    warmup_steps: u64,
    wall_s: f64,
    steps_per_s: f64,
    pips: f64,
    pairs_per_step: f64,
    peak_rss_bytes: Option<u64>,
    bytes_per_particle: Option<f64>,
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

/// The fastest of `runs`.
fn fastest(runs: Vec<RunSummary>) -> RunSummary {
    runs.into_iter()
        .max_by(|a, b| a.steps_per_s.total_cmp(&b.steps_per_s))
        .expect("at least one run")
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
                    let off = fastest(without).steps_per_s;
                    100.0 * (off / best.steps_per_s - 1.0)
                });
                let case = Case {
                    backend: backend.clone(),
                    threads: best.threads,
                    target,
                    particles: best.fluid + best.boundary,
                    dp: best.dp,
                    steps: best.steps,
                    warmup_steps: best.warmup_steps,
                    runs: args.repeat,
                    wall_s: best.wall_s,
                    steps_per_s: best.steps_per_s,
                    pips: best.pips,
                    pairs_per_step: best.pairs_per_step,
                    peak_rss_bytes: best.peak_rss_bytes,
                    bytes_per_particle: best.bytes_per_particle,
                    speedup_vs_cpu: None,
                    profiler_overhead_pct: overhead,
                };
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
        let svg = super::plot::svg(&scene.name, &cases)
            .map_err(|e| CliError::Other(format!("cannot draw the bench chart: {e}")))?;
        write(&dir.join("bench.svg"), &svg)?;
        println!("bench: {}", dir.display());
    }
    Ok(())
}

/// Fills each case's speed-up over the `cpu` case of the same count and threads.
fn speedups(cases: &mut [Case]) {
    let rates: Vec<(Option<u64>, u64, usize, f64)> = cases
        .iter()
        .filter(|c| c.backend == "cpu")
        .map(|c| (c.target, c.particles, c.threads, c.steps_per_s))
        .collect();
    for c in cases.iter_mut() {
        c.speedup_vs_cpu = rates
            .iter()
            .find(|r| r.0 == c.target && r.1 == c.particles && r.2 == c.threads)
            .map(|r| c.steps_per_s / r.3);
    }
}

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    write_atomic(path, |w| w.write_all(text.as_bytes()))
        .map_err(|e| CliError::Other(format!("{}: {e}", path.display())))
}

fn header(overhead: bool) -> String {
    let mut t = "| backend | threads | particles | dp | steps | wall s | steps/s | PIPS | vs cpu | peak MB | B/particle |".to_owned();
    let mut rule = "|---|---|---|---|---|---|---|---|---|---|---|".to_owned();
    if overhead {
        t.push_str(" layer cost |");
        rule.push_str("---|");
    }
    format!("{t}\n{rule}")
}

fn row(c: &Case, overhead: bool) -> String {
    let mut t = format!(
        "| {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.3e} | {} | {} | {} |",
        c.backend,
        c.threads,
        c.particles,
        c.dp,
        c.steps,
        c.wall_s,
        c.steps_per_s,
        c.pips,
        c.speedup_vs_cpu
            .map_or("-".to_owned(), |s| format!("{s:.2}x")),
        c.peak_rss_bytes
            .map_or("-".to_owned(), |b| format!("{:.1}", b as f64 / 1e6)),
        c.bytes_per_particle
            .map_or("-".to_owned(), |b| format!("{b:.0}")),
    );
    if overhead {
        let _ = write!(
            t,
            " {} |",
            c.profiler_overhead_pct
                .map_or("-".to_owned(), |p| format!("{p:+.2}%"))
        );
    }
    t
}

fn table(cases: &[Case], overhead: bool) -> String {
    let mut t = header(overhead);
    for c in cases {
        t.push('\n');
        t.push_str(&row(c, overhead));
    }
    t.push('\n');
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_stay_with_their_default() {
        assert_eq!(
            backend_list(Some("cpu,gpu,gpu,interact=cpu,filter=cpu")).unwrap(),
            ["cpu", "gpu", "gpu,interact=cpu,filter=cpu"]
        );
        assert_eq!(backend_list(None).unwrap(), ["cpu"]);
        assert!(backend_list(Some("interact=gpu")).is_err());
    }
}
