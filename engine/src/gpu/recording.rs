//! A step's GPU work recorded into one command encoder and submitted once, as vello's
//! `Recording` gathers a frame's dispatches: a submit costs the host far more than a
//! dispatch does, and a step holds dozens of dispatches.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use sluice_profiling::GPU_SUBMIT_TARGET;

/// The encoder the dispatches of the current step go into, and the submits so far.
#[derive(Default)]
pub struct Recording {
    encoder: Mutex<Option<wgpu::CommandEncoder>>,
    submits: AtomicU64,
}

impl Recording {
    /// Records into the open encoder (opening one if none is).
    pub fn encode<R>(
        &self,
        device: &wgpu::Device,
        record: impl FnOnce(&mut wgpu::CommandEncoder) -> R,
    ) -> R {
        let mut open = self.encoder.lock().expect("recording lock");
        let encoder =
            open.get_or_insert_with(|| device.create_command_encoder(&Default::default()));
        record(encoder)
    }

    /// Submits what was recorded, if anything; `why` names the submit in the profile
    /// (`step`, `transfer`, `write`).
    pub fn submit(&self, queue: &wgpu::Queue, why: &'static str) {
        let Some(encoder) = self.encoder.lock().expect("recording lock").take() else {
            return;
        };
        queue.submit([encoder.finish()]);
        self.submits.fetch_add(1, Ordering::Relaxed);
        tracing::info!(target: GPU_SUBMIT_TARGET, why);
    }

    /// Submits made so far on this device.
    pub fn submits(&self) -> u64 {
        self.submits.load(Ordering::Relaxed)
    }
}
