//! The Chrome trace event format (Perfetto and chrome://tracing read it), written here
//! rather than by `tracing-chrome` because a run's trace must be bounded (a 6 s
//! validation is 40,000 steps) and written whole, atomically, at the end of the run.

use std::time::{Duration, Instant};

use serde::Serialize;

#[derive(Serialize)]
struct Event {
    name: &'static str,
    cat: String,
    ph: &'static str,
    /// Microseconds since the trace began.
    ts: f64,
    dur: f64,
    pid: u32,
    tid: u32,
}

#[derive(Serialize)]
struct File<'a> {
    #[serde(rename = "traceEvents")]
    trace_events: &'a [Event],
    #[serde(rename = "displayTimeUnit")]
    display_time_unit: &'static str,
}

pub(crate) struct Trace {
    origin: Instant,
    steps: u64,
    steps_left: u64,
    events: Vec<Event>,
}

impl Trace {
    pub fn new(steps: u64, origin: Instant) -> Trace {
        Trace {
            origin,
            steps,
            steps_left: steps,
            events: Vec::new(),
        }
    }

    /// The same bound, started again from now.
    pub fn restarted(self) -> Trace {
        Trace::new(self.steps, Instant::now())
    }

    pub fn is_full(&self) -> bool {
        self.steps_left == 0
    }

    /// A span that began at `start` and lasted `dur`; `step` marks a step's own span,
    /// which counts against the bound.
    pub fn push(&mut self, name: &'static str, cat: &str, start: Instant, dur: Duration) {
        if self.is_full() {
            return;
        }
        self.events.push(Event {
            name,
            cat: cat.to_owned(),
            ph: "X",
            ts: start.saturating_duration_since(self.origin).as_secs_f64() * 1e6,
            dur: dur.as_secs_f64() * 1e6,
            pid: 1,
            tid: 1,
        });
    }

    pub fn step_done(&mut self) {
        self.steps_left = self.steps_left.saturating_sub(1);
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(&File {
            trace_events: &self.events,
            display_time_unit: "ms",
        })
        .expect("trace events serialise")
    }
}
