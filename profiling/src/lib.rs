//! A tracing layer that times every span carrying a `category` field (the systems'
//! spans, opened by the executor) and aggregates them per span name.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tracing::Subscriber;
use tracing::field::{Field, Visit};
use tracing::span::{Attributes, Id};
use tracing_subscriber::Layer;
use tracing_subscriber::layer::Context;
use tracing_subscriber::registry::LookupSpan;

/// One system's totals.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub name: &'static str,
    pub category: String,
    pub count: u64,
    pub total: Duration,
    /// GPU time of its passes (timestamp queries), for a system that ran on the GPU
    /// on an adapter that has them; `total` is then the host's time to submit and wait.
    pub gpu: Option<Duration>,
}

/// The figures gathered so far; cheap to clone, shared with the layer.
#[derive(Clone, Default)]
pub struct Profile {
    rows: Arc<Mutex<Vec<Row>>>,
}

impl Profile {
    /// Rows in the order the spans first closed (the pipeline's order).
    pub fn rows(&self) -> Vec<Row> {
        self.rows.lock().expect("profile lock").clone()
    }

    /// Total time per category, in first-seen order.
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

    pub fn total(&self) -> Duration {
        self.rows().iter().map(|r| r.total).sum()
    }

    pub fn reset(&self) {
        self.rows.lock().expect("profile lock").clear();
    }

    fn add(&self, name: &'static str, category: &str, elapsed: Duration) {
        let mut rows = self.rows.lock().expect("profile lock");
        match rows.iter_mut().find(|r| r.name == name) {
            Some(r) => {
                r.count += 1;
                r.total += elapsed;
            }
            None => rows.push(Row {
                name,
                category: category.to_owned(),
                count: 1,
                total: elapsed,
                gpu: None,
            }),
        }
    }

    fn add_gpu(&self, name: &str, elapsed: Duration) {
        let mut rows = self.rows.lock().expect("profile lock");
        if let Some(r) = rows.iter_mut().find(|r| r.name == name) {
            *r.gpu.get_or_insert(Duration::ZERO) += elapsed;
        }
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
}

/// The GPU time events of `sluice_engine::gpu::Timer`: `system` and `ns`.
#[derive(Default)]
struct GpuTimeVisitor {
    system: Option<String>,
    ns: Option<u64>,
}

impl Visit for GpuTimeVisitor {
    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "system" {
            self.system = Some(value.to_owned());
        }
    }

    fn record_u64(&mut self, field: &Field, value: u64) {
        if field.name() == "ns" {
            self.ns = Some(value);
        }
    }

    fn record_debug(&mut self, _: &Field, _: &dyn std::fmt::Debug) {}
}

/// The target of the events that carry a GPU system's time (fields `system`, the span
/// name, and `ns`), which `sluice_engine::gpu::Timer` emits once per step and system.
pub const GPU_TIME_TARGET: &str = "sluice::gpu_time";

pub struct ProfileLayer {
    profile: Profile,
}

impl ProfileLayer {
    pub fn new() -> (ProfileLayer, Profile) {
        let profile = Profile::default();
        (
            ProfileLayer {
                profile: profile.clone(),
            },
            profile,
        )
    }
}

struct Timing {
    category: String,
    entered: Option<Instant>,
}

#[derive(Default)]
struct CategoryVisitor(Option<String>);

impl Visit for CategoryVisitor {
    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "category" {
            self.0 = Some(value.to_owned());
        }
    }

    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        if field.name() == "category" {
            self.0 = Some(format!("{value:?}"));
        }
    }
}

impl<S> Layer<S> for ProfileLayer
where
    S: Subscriber + for<'a> LookupSpan<'a>,
{
    fn on_new_span(&self, attrs: &Attributes<'_>, id: &Id, ctx: Context<'_, S>) {
        let mut visitor = CategoryVisitor::default();
        attrs.record(&mut visitor);
        if let (Some(category), Some(span)) = (visitor.0, ctx.span(id)) {
            span.extensions_mut().insert(Timing {
                category,
                entered: None,
            });
        }
    }

    fn on_event(&self, event: &tracing::Event<'_>, _: Context<'_, S>) {
        if event.metadata().target() != GPU_TIME_TARGET {
            return;
        }
        let mut visitor = GpuTimeVisitor::default();
        event.record(&mut visitor);
        if let (Some(system), Some(ns)) = (visitor.system, visitor.ns) {
            self.profile.add_gpu(&system, Duration::from_nanos(ns));
        }
    }

    fn on_enter(&self, id: &Id, ctx: Context<'_, S>) {
        if let Some(span) = ctx.span(id)
            && let Some(t) = span.extensions_mut().get_mut::<Timing>()
        {
            t.entered = Some(Instant::now());
        }
    }

    fn on_exit(&self, id: &Id, ctx: Context<'_, S>) {
        if let Some(span) = ctx.span(id) {
            let mut ext = span.extensions_mut();
            if let Some(t) = ext.get_mut::<Timing>()
                && let Some(start) = t.entered.take()
            {
                self.profile.add(span.name(), &t.category, start.elapsed());
            }
        }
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

/// Groups rows by name, for lookups.
pub fn by_name(rows: &[Row]) -> HashMap<&'static str, &Row> {
    rows.iter().map(|r| (r.name, r)).collect()
}
