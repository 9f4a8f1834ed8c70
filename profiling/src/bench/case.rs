use serde::{Deserialize, Serialize};

use crate::Throughput;

/// One benchmarked combination: a particle count, a pipeline and a thread count.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Case {
    pub backend: String,
    /// The count asked for, if any; `particles` is what the chosen dp gave.
    pub target: Option<u64>,
    pub particles: u64,
    /// Runs of the case; the figures are the fastest run's.
    pub runs: u32,
    #[serde(flatten)]
    pub run: Figures,
    /// steps/s over the `cpu` pipeline's at the same count and threads.
    pub speedup_vs_cpu: Option<f64>,
    /// What the profiling layer costs: steps/s without it over steps/s with it, less
    /// one, in percent (the fastest run of each).
    pub profiler_overhead_pct: Option<f64>,
}

/// A run's figures, as its `--json` summary gives them and a case keeps them.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Figures {
    pub threads: usize,
    /// The CPU pair loops' lane width (`scalar`, `avx2`, `avx512`).
    #[serde(default)]
    pub lanes: String,
    pub dp: f32,
    #[serde(flatten)]
    pub rate: Throughput,
    pub peak_rss_bytes: Option<u64>,
    pub bytes_per_particle: Option<f64>,
}

/// What a case reads from its run's `--json` summary.
#[derive(Deserialize)]
pub struct RunSummary {
    pub fluid: u64,
    pub boundary: u64,
    #[serde(flatten)]
    pub figures: Figures,
}

impl Case {
    /// The case of `backend` at `target` from its fastest run, `best` of `runs`, and the
    /// layer's cost where it was measured (no speed-up yet: `speedups` fills it).
    pub fn new(
        backend: &str,
        target: Option<u64>,
        runs: u32,
        best: RunSummary,
        profiler_overhead_pct: Option<f64>,
    ) -> Case {
        Case {
            backend: backend.to_owned(),
            target,
            particles: best.fluid + best.boundary,
            runs,
            run: best.figures,
            speedup_vs_cpu: None,
            profiler_overhead_pct,
        }
    }
}

/// The fastest of `runs`.
pub fn fastest(runs: Vec<RunSummary>) -> RunSummary {
    runs.into_iter()
        .max_by(|a, b| {
            a.figures
                .rate
                .steps_per_s
                .total_cmp(&b.figures.rate.steps_per_s)
        })
        .expect("at least one run")
}

/// Fills each case's speed-up over the `cpu` case of the same count and threads.
pub fn speedups(cases: &mut [Case]) {
    let rates: Vec<(Option<u64>, u64, usize, f64)> = cases
        .iter()
        .filter(|c| c.backend == "cpu")
        .map(|c| (c.target, c.particles, c.run.threads, c.run.rate.steps_per_s))
        .collect();
    for c in cases.iter_mut() {
        c.speedup_vs_cpu = rates
            .iter()
            .find(|r| r.0 == c.target && r.1 == c.particles && r.2 == c.run.threads)
            .map(|r| c.run.rate.steps_per_s / r.3);
    }
}

/// Splits `cpu,gpu,gpu,interact=cpu` into pipelines: an override (`system=backend`)
/// belongs to the default before it, so `gpu,interact=cpu` stays one pipeline. None
/// is the CPU's alone; an override before any default is an error that says so.
pub fn backend_list(spec: Option<&str>) -> Result<Vec<String>, String> {
    let Some(spec) = spec else {
        return Ok(vec!["cpu".to_owned()]);
    };
    let mut out: Vec<String> = Vec::new();
    for token in spec.split(',').map(str::trim) {
        if token.contains('=') {
            let Some(last) = out.last_mut() else {
                return Err(format!(
                    "--backend {spec}: the override `{token}` comes before any default \
                     (expected e.g. `gpu,{token}`)"
                ));
            };
            last.push(',');
            last.push_str(token);
        } else {
            out.push(token.to_owned());
        }
    }
    Ok(out)
}

/// Parses `10k`, `2.5M`, `100000`: None where `text` is no count of at least one.
pub fn parse_count(text: &str) -> Option<u64> {
    let t = text.trim();
    let (digits, scale) = match t.char_indices().last() {
        Some((i, 'k' | 'K')) => (&t[..i], 1e3),
        Some((i, 'm' | 'M')) => (&t[..i], 1e6),
        _ => (t, 1.0),
    };
    match digits.parse::<f64>() {
        Ok(v) if v.is_finite() && v * scale >= 1.0 => Some((v * scale).round() as u64),
        _ => None,
    }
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

    #[test]
    fn counts_with_suffixes() {
        assert_eq!(parse_count("10k").unwrap(), 10_000);
        assert_eq!(parse_count("2.5M").unwrap(), 2_500_000);
        assert_eq!(parse_count("123456").unwrap(), 123_456);
        assert!(parse_count("ten").is_none());
        assert!(parse_count("0").is_none());
        assert!(parse_count("-5k").is_none());
    }
}
