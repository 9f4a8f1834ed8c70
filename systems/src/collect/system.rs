use std::sync::Arc;

use sluice_engine::{StepError, System, SystemInfo, View, declare};

use crate::link::Link;

/// Collect: each gauge row `probe` took this step, summed over the ranks. A gauge point
/// is read by the rank that owns it and is 0 on the others, and a body's force is each
/// rank's sum over its own particles, so the sum is what one process reads. Every
/// rank samples at the same steps (they share the clock), so each calls the reduction
/// as often.
pub struct Collect {
    info: SystemInfo,
    link: Arc<Link>,
    /// Rows of the log already summed.
    done: usize,
}

impl Collect {
    pub fn new(link: Arc<Link>) -> Collect {
        let info = declare!("collect", Comm, reads[Gauges], writes[Gauges]);
        Collect {
            info,
            link,
            done: 0,
        }
    }
}

impl System for Collect {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let log = v.gauges.get_mut();
        // Counted over the whole run: the recorder moves rows to disk at each output,
        // and a restart goes on after the rows its checkpoint had.
        let first = log.rows_on_disk();
        for row in &mut log.rows[self.done.max(first) - first..] {
            self.link.comm.sum_f32s(row);
        }
        self.done = log.total_rows();
        Ok(())
    }
}
