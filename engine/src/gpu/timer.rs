//! GPU time of each system, from timestamp queries around every compute pass, where the
//! adapter has them: the host's span of a GPU system times only its submission (and any
//! wait), not the work.

use std::sync::Mutex;

/// Passes timed per step at most; later ones in the same step go untimed.
const PASSES: u32 = 512;

use sluice_profiling::GPU_TIME_TARGET;

pub struct Timer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    /// Nanoseconds per timestamp tick.
    period: f64,
    /// The system (span name) of each timed pass this step, in query order.
    pending: Mutex<Vec<&'static str>>,
}

impl Timer {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Timer {
        Timer {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("system timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * PASSES,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: 16 * PASSES as u64,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            period: queue.get_timestamp_period() as f64,
            pending: Mutex::new(Vec::new()),
        }
    }

    /// The timestamp writes of the next pass, labelled with the system whose span is
    /// current (the executor enters it), or `None` once this step's queries are used.
    pub fn next_pass(&self) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        let name = tracing::Span::current().metadata()?.name();
        let mut pending = self.pending.lock().expect("timer lock");
        let i = pending.len() as u32;
        if i == PASSES {
            return None;
        }
        pending.push(name);
        Some(wgpu::ComputePassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(2 * i),
            end_of_pass_write_index: Some(2 * i + 1),
        })
    }

    /// Records the resolve and the copy of this step's timestamps into `staging` at
    /// `offset`; returns the labels of the passes copied (and forgets them).
    pub fn copy_out(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        staging: &wgpu::Buffer,
        offset: u64,
    ) -> Vec<&'static str> {
        let labels = std::mem::take(&mut *self.pending.lock().expect("timer lock"));
        if !labels.is_empty() {
            let n = 2 * labels.len() as u32;
            encoder.resolve_query_set(&self.queries, 0..n, &self.resolve, 0);
            encoder.copy_buffer_to_buffer(&self.resolve, 0, staging, offset, 8 * n as u64);
        }
        labels
    }

    /// Bytes `copy_out` needs for a step's passes at most.
    pub fn capacity(&self) -> u64 {
        16 * PASSES as u64
    }

    /// Sums each system's passes and emits one event per system with its GPU time.
    pub fn report(&self, labels: &[&'static str], ticks: &[u64]) {
        let mut sums: Vec<(&'static str, f64)> = Vec::new();
        for (i, &name) in labels.iter().enumerate() {
            let (begin, end) = (ticks[2 * i], ticks[2 * i + 1]);
            let ns = end.saturating_sub(begin) as f64 * self.period;
            match sums.iter_mut().find(|(n, _)| *n == name) {
                Some((_, t)) => *t += ns,
                None => sums.push((name, ns)),
            }
        }
        for (system, ns) in sums {
            tracing::info!(target: GPU_TIME_TARGET, system, ns = ns as u64);
        }
    }
}
