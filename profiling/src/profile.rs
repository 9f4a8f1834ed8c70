use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use crate::report::GaugeBatches;
use crate::stats::{Samples, Stats};
use crate::trace::Trace;

/// One span name's figures: a system, a transfer or an output write.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub name: &'static str,
    pub category: String,
    /// Times the span ran.
    pub count: u64,
    /// Host time inside the span, less the time of categorised spans nested in it, so
    /// the rows of a step add up to the step.
    pub total: Duration,
    /// GPU time of its passes (timestamp queries), for a system that ran on the GPU
    /// on an adapter that has them; `total` is then the host's time to submit and wait.
    pub gpu: Option<Duration>,
    /// Seconds per step in which it ran; outside steps, per run.
    pub samples: Samples,
    pub gpu_samples: Samples,
}

impl Row {
    pub fn stats(&self) -> Stats {
        Stats::of(&self.samples)
    }

    pub fn gpu_stats(&self) -> Option<Stats> {
        self.gpu.map(|_| Stats::of(&self.gpu_samples))
    }
}

/// A category's per-step sums (host and GPU), in first-seen order.
#[derive(Clone, Debug, Default)]
pub(crate) struct CategorySamples {
    pub name: String,
    pub host: Samples,
    pub gpu: Samples,
}

#[derive(Default)]
pub(crate) struct Inner {
    pub rows: Vec<Row>,
    /// Time each row has gathered in the step now open: (row, host s, GPU s).
    open: Vec<(usize, f64, Option<f64>)>,
    in_step: bool,
    pub steps: Samples,
    /// `queue.submit`s made inside steps.
    pub submits: u64,
    /// Gauge batches read back (in steps and at outputs), the samples in them, and the
    /// submits the read-backs added.
    pub gauges: GaugeBatches,
    pub categories: Vec<CategorySamples>,
    pub trace: Option<Trace>,
}

impl Inner {
    fn row(&mut self, name: &'static str, category: &str) -> usize {
        match self.rows.iter().position(|r| r.name == name) {
            Some(i) => i,
            None => {
                self.rows.push(Row {
                    name,
                    category: category.to_owned(),
                    count: 0,
                    total: Duration::ZERO,
                    gpu: None,
                    samples: Samples::default(),
                    gpu_samples: Samples::default(),
                });
                self.rows.len() - 1
            }
        }
    }

    fn category(&mut self, name: &str) -> &mut CategorySamples {
        let i = match self.categories.iter().position(|c| c.name == name) {
            Some(i) => i,
            None => {
                self.categories.push(CategorySamples {
                    name: name.to_owned(),
                    ..Default::default()
                });
                self.categories.len() - 1
            }
        };
        &mut self.categories[i]
    }

    pub fn add(&mut self, name: &'static str, category: &str, elapsed: Duration) {
        let i = self.row(name, category);
        let row = &mut self.rows[i];
        row.count += 1;
        row.total += elapsed;
        let s = elapsed.as_secs_f64();
        if self.in_step {
            match self.open.iter_mut().find(|o| o.0 == i) {
                Some(o) => o.1 += s,
                None => self.open.push((i, s, None)),
            }
        } else {
            row.samples.push(s);
            self.category(category).host.push(s);
        }
    }

    pub fn add_gpu(&mut self, name: &str, elapsed: Duration) {
        let Some(i) = self.rows.iter().position(|r| r.name == name) else {
            return;
        };
        *self.rows[i].gpu.get_or_insert(Duration::ZERO) += elapsed;
        let s = elapsed.as_secs_f64();
        match self.open.iter_mut().find(|o| o.0 == i) {
            Some(o) => *o.2.get_or_insert(0.0) += s,
            None => self.open.push((i, 0.0, Some(s))),
        }
        if !self.in_step {
            self.close_open();
        }
    }

    /// Counts a submit, if it belongs to a step (a download for output does not).
    pub fn add_submit(&mut self) {
        if self.in_step {
            self.submits += 1;
        }
    }

    pub fn add_gauge_batch(&mut self, rows: u64, submits: u64) {
        self.gauges.count += 1;
        self.gauges.rows += rows;
        self.gauges.submits += submits;
    }

    pub fn open_step(&mut self) {
        self.in_step = true;
    }

    /// Files the step's gathered times as one sample per row and per category.
    pub fn close_step(&mut self, elapsed: Duration) {
        self.steps.push(elapsed.as_secs_f64());
        self.close_open();
        self.in_step = false;
    }

    fn close_open(&mut self) {
        let open = std::mem::take(&mut self.open);
        let mut sums: Vec<(String, f64, Option<f64>)> = Vec::new();
        for (i, host, gpu) in open {
            let row = &mut self.rows[i];
            row.samples.push(host);
            if let Some(g) = gpu {
                row.gpu_samples.push(g);
            }
            match sums.iter_mut().find(|s| s.0 == row.category) {
                Some(s) => {
                    s.1 += host;
                    if let Some(g) = gpu {
                        *s.2.get_or_insert(0.0) += g;
                    }
                }
                None => sums.push((row.category.clone(), host, gpu)),
            }
        }
        for (name, host, gpu) in sums {
            let c = self.category(&name);
            c.host.push(host);
            if let Some(g) = gpu {
                c.gpu.push(g);
            }
        }
    }
}

/// The figures gathered so far; cheap to clone, shared with the layer.
#[derive(Clone, Default)]
pub struct Profile {
    inner: Arc<Mutex<Inner>>,
}

impl Profile {
    pub(crate) fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().expect("profile lock")
    }

    /// Rows in the order the spans first closed (the pipeline's order).
    pub fn rows(&self) -> Vec<Row> {
        self.lock().rows.clone()
    }

    /// Host time per category, in first-seen order.
    pub fn by_category(&self) -> Vec<(String, Duration)> {
        let mut out: Vec<(String, Duration)> = Vec::new();
        for r in self.rows() {
            match out.iter_mut().find(|(c, _)| *c == r.category) {
                Some((_, t)) => *t += r.total,
                None => out.push((r.category.clone(), r.total)),
            }
        }
        out
    }

    /// GPU time per category, over the systems that have one.
    pub fn gpu_by_category(&self) -> Vec<(String, Duration)> {
        let mut out: Vec<(String, Duration)> = Vec::new();
        for r in self.rows() {
            let Some(gpu) = r.gpu else { continue };
            match out.iter_mut().find(|(c, _)| *c == r.category) {
                Some((_, t)) => *t += gpu,
                None => out.push((r.category.clone(), gpu)),
            }
        }
        out
    }

    /// Host time of every row.
    pub fn total(&self) -> Duration {
        self.lock().rows.iter().map(|r| r.total).sum()
    }

    /// Wall time of the step spans, seconds.
    pub fn steps(&self) -> Samples {
        self.lock().steps.clone()
    }

    /// Forgets everything gathered (after a warm-up), keeping any trace's settings.
    pub fn reset(&self) {
        let mut inner = self.lock();
        let trace = inner.trace.take().map(Trace::restarted);
        *inner = Inner {
            trace,
            ..Default::default()
        };
    }

    /// Keeps every span of the next `steps` steps (and the output between them) for a
    /// Chrome trace.
    pub fn record_trace(&self, steps: u64) {
        self.lock().trace = Some(Trace::new(steps, Instant::now()));
    }

    /// The Chrome trace (JSON) of what `record_trace` kept.
    pub fn chrome_trace(&self) -> Option<String> {
        self.lock().trace.as_ref().map(Trace::to_json)
    }
}

/// Shares of a total, for summaries: (name, seconds, percent).
pub fn shares(parts: &[(String, Duration)]) -> Vec<(String, f64, f64)> {
    let total: f64 = parts.iter().map(|(_, d)| d.as_secs_f64()).sum();
    parts
        .iter()
        .map(|(n, d)| {
            let s = d.as_secs_f64();
            (
                n.clone(),
                s,
                if total > 0.0 { 100.0 * s / total } else { 0.0 },
            )
        })
        .collect()
}
