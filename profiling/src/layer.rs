use std::time::{Duration, Instant};

use tracing::Subscriber;
use tracing::field::{Field, Visit};
use tracing::span::{Attributes, Id};
use tracing_subscriber::Layer;
use tracing_subscriber::layer::Context;
use tracing_subscriber::registry::LookupSpan;

use crate::profile::Profile;

/// The name of the span the executor opens around each whole step: its time is the
/// step's, against which the rows' shares are taken.
pub const STEP_SPAN: &str = "step";

/// The target of the events that carry a GPU system's time (fields `system`, the span
/// name, and `ns`), which `sluice_engine::gpu::Timer` emits once per step and system.
pub const GPU_TIME_TARGET: &str = "sluice::gpu_time";

/// The target of the event `sluice_engine::gpu::Recording` emits at each `queue.submit`
/// (field `why`: `step`, `transfer` or `write`).
pub const GPU_SUBMIT_TARGET: &str = "sluice::gpu_submit";

/// The target of the event a GPU probe emits each time it reads a batch of gauge
/// samples back (fields `rows`, the samples in it, and `submits`, those the read-back
/// added).
pub const GAUGE_BATCH_TARGET: &str = "sluice::gauge_batch";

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
    /// Time of categorised spans nested in this one during the current entry.
    nested: Duration,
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

#[derive(Default)]
struct GaugeBatchVisitor {
    rows: u64,
    submits: u64,
}

impl Visit for GaugeBatchVisitor {
    fn record_u64(&mut self, field: &Field, value: u64) {
        match field.name() {
            "rows" => self.rows = value,
            "submits" => self.submits = value,
            _ => {}
        }
    }

    fn record_debug(&mut self, _: &Field, _: &dyn std::fmt::Debug) {}
}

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

impl<S> Layer<S> for ProfileLayer
where
    S: Subscriber + for<'a> LookupSpan<'a>,
{
    fn on_new_span(&self, attrs: &Attributes<'_>, id: &Id, ctx: Context<'_, S>) {
        let category = if attrs.metadata().name() == STEP_SPAN {
            Some(STEP_SPAN.to_owned())
        } else {
            let mut visitor = CategoryVisitor::default();
            attrs.record(&mut visitor);
            visitor.0
        };
        if let (Some(category), Some(span)) = (category, ctx.span(id)) {
            span.extensions_mut().insert(Timing {
                category,
                entered: None,
                nested: Duration::ZERO,
            });
        }
    }

    fn on_event(&self, event: &tracing::Event<'_>, _: Context<'_, S>) {
        if event.metadata().target() == GPU_SUBMIT_TARGET {
            self.profile.lock().add_submit();
            return;
        }
        if event.metadata().target() == GAUGE_BATCH_TARGET {
            let mut visitor = GaugeBatchVisitor::default();
            event.record(&mut visitor);
            self.profile
                .lock()
                .add_gauge_batch(visitor.rows, visitor.submits);
            return;
        }
        if event.metadata().target() != GPU_TIME_TARGET {
            return;
        }
        let mut visitor = GpuTimeVisitor::default();
        event.record(&mut visitor);
        if let (Some(system), Some(ns)) = (visitor.system, visitor.ns) {
            self.profile
                .lock()
                .add_gpu(&system, Duration::from_nanos(ns));
        }
    }

    fn on_enter(&self, id: &Id, ctx: Context<'_, S>) {
        let Some(span) = ctx.span(id) else { return };
        let mut ext = span.extensions_mut();
        let Some(t) = ext.get_mut::<Timing>() else {
            return;
        };
        t.entered = Some(Instant::now());
        t.nested = Duration::ZERO;
        if t.category == STEP_SPAN {
            self.profile.lock().open_step();
        }
    }

    fn on_exit(&self, id: &Id, ctx: Context<'_, S>) {
        let Some(span) = ctx.span(id) else { return };
        let (category, start, elapsed, nested) = {
            let mut ext = span.extensions_mut();
            let Some(t) = ext.get_mut::<Timing>() else {
                return;
            };
            let Some(start) = t.entered.take() else {
                return;
            };
            (t.category.clone(), start, start.elapsed(), t.nested)
        };
        let mut profile = self.profile.lock();
        if let Some(trace) = &mut profile.trace {
            trace.push(span.name(), &category, start, elapsed);
        }
        if category == STEP_SPAN {
            profile.close_step(elapsed);
            if let Some(trace) = &mut profile.trace {
                trace.step_done();
            }
            return;
        }
        profile.add(span.name(), &category, elapsed.saturating_sub(nested));
        drop(profile);
        // The nearest timed ancestor other than the step gives this time up.
        if let Some(parent) = span
            .scope()
            .skip(1)
            .find(|s| s.extensions().get::<Timing>().is_some())
            && let Some(t) = parent.extensions_mut().get_mut::<Timing>()
            && t.category != STEP_SPAN
        {
            t.nested += elapsed;
        }
    }
}

#[cfg(test)]
mod tests {
    use std::thread::sleep;
    use std::time::Duration;

    use tracing_subscriber::layer::SubscriberExt;

    use super::*;

    /// Two steps, each a PI span holding a nested transfer: the PI row keeps only its
    /// own time, the rows add up to the steps, and each step is one sample per row.
    #[test]
    fn nested_spans_give_their_time_up_and_steps_are_samples() {
        let (layer, profile) = ProfileLayer::new();
        let subscriber = tracing_subscriber::registry().with(layer);
        tracing::subscriber::with_default(subscriber, || {
            for _ in 0..2 {
                let _step = tracing::info_span!("step").entered();
                let _pi = tracing::info_span!("interact", category = "PI").entered();
                sleep(Duration::from_millis(20));
                {
                    let _t = tracing::info_span!("download", category = "transfer").entered();
                    sleep(Duration::from_millis(30));
                }
                tracing::info_span!("uncategorised").in_scope(|| sleep(Duration::from_millis(1)));
            }
            let _out = tracing::info_span!("write", category = "output").entered();
        });
        let rows = profile.rows();
        let names: Vec<&str> = rows.iter().map(|r| r.name).collect();
        assert_eq!(names, ["download", "interact", "write"]);
        let (download, interact) = (&rows[0], &rows[1]);
        assert_eq!(download.samples.len(), 2);
        assert_eq!(interact.samples.len(), 2);
        assert_eq!(rows[2].samples.len(), 1, "output outside the steps");
        for (&d, &i) in download.samples.kept().iter().zip(interact.samples.kept()) {
            // Sleeps overshoot on a loaded machine, so the bounds are loose above; what
            // they must tell apart is 21 ms from the 51 ms that includes the nested span.
            assert!((0.030..0.050).contains(&d), "download {d}");
            // Its own 20 ms and the uncategorised 1 ms, not the nested 30 ms.
            assert!((0.021..0.045).contains(&i), "interact {i}");
        }
        let steps = profile.steps();
        assert_eq!(steps.len(), 2);
        let rows_sum: f64 = rows[..2].iter().map(|r| r.total.as_secs_f64()).sum();
        let steps_sum = steps.total();
        assert!(
            (rows_sum / steps_sum - 1.0).abs() < 0.02,
            "rows {rows_sum} s, steps {steps_sum} s"
        );
    }

    #[test]
    fn gpu_time_events_land_on_their_system_and_step() {
        let (layer, profile) = ProfileLayer::new();
        let subscriber = tracing_subscriber::registry().with(layer);
        tracing::subscriber::with_default(subscriber, || {
            for ns in [1_000_000u64, 3_000_000] {
                let _step = tracing::info_span!("step").entered();
                tracing::info_span!("interact", category = "PI").in_scope(|| {});
                tracing::info!(target: GPU_TIME_TARGET, system = "interact", ns);
            }
        });
        let row = &profile.rows()[0];
        assert_eq!(row.gpu, Some(Duration::from_millis(4)));
        assert_eq!(row.gpu_samples.kept(), [1e-3, 3e-3]);
    }
}
