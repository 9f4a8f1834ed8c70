//! A request from outside to stop a run (a job scheduler's SIGTERM, a user's Ctrl-C):
//! the command line's signal handler writes the signal's number into `requests()`, and
//! the run stops at the end of the step under way, with its end state written as a
//! checkpoint by the recorder's `finish`, as at the end of any run. The ranks of a
//! distributed run agree on the step: a signal may reach them at different steps, so
//! each asks the others after every step, and all stop once any has one.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use super::observer::Observer;
use crate::comm::Comm;
use crate::simulation::Simulation;

static REQUESTS: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

/// The signal a run was asked to stop by (0: none), for a handler to set.
pub fn requests() -> Arc<AtomicUsize> {
    REQUESTS
        .get_or_init(|| Arc::new(AtomicUsize::new(0)))
        .clone()
}

/// Where a signal stopped a run, in the words of every command's message (`run`'s,
/// `validate`'s), so a user reads the same line from each.
pub fn stopped_at(signal: usize, step: u64, time: f64) -> String {
    let name = match signal {
        2 => "SIGINT".to_owned(),
        15 => "SIGTERM".to_owned(),
        n => format!("signal {n}"),
    };
    format!("stopped by {name} at step {step}, t = {time:.6} s")
}

/// Stops the run once a signal is in (on any rank).
pub(super) struct Interrupt {
    requests: Arc<AtomicUsize>,
    world: Option<Arc<dyn Comm>>,
    /// The signal the run stopped for.
    pub signal: Option<usize>,
}

impl Interrupt {
    pub fn new(world: Option<Arc<dyn Comm>>) -> Interrupt {
        Interrupt {
            requests: requests(),
            world,
            signal: None,
        }
    }
}

impl Observer for Interrupt {
    fn stop(&mut self, _sim: &Simulation) -> bool {
        let mine = self.requests.load(Ordering::Relaxed) as u64;
        // SIGINT (2) and SIGTERM (15): the largest of the ranks' is one of those sent.
        let signal = match &self.world {
            Some(w) => {
                let mut all = vec![0u64; w.size()];
                all[w.rank()] = mine;
                w.sum_u64s(&mut all);
                all.into_iter().max().unwrap_or(0)
            }
            None => mine,
        };
        if signal != 0 {
            self.signal = Some(signal as usize);
        }
        signal != 0
    }
}
