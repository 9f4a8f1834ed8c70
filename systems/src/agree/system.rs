use std::sync::Arc;

use sluice_engine::{StepError, System, SystemInfo, View, declare};

use crate::link::Link;

/// Agree: every rank takes the smallest of the ranks' dt, so that all advance by the
/// same step. dt falls as each maximum it is made of rises, so the smallest of the
/// ranks' dt is the dt of the largest maxima: what one process computes over all the
/// particles. The run's dt range is the agreed dt's: `reduce` recorded this rank's
/// own, which `agree` keeps apart and overwrites.
pub struct Agree {
    info: SystemInfo,
    link: Arc<Link>,
    /// The smallest and largest agreed dt so far.
    range: (f32, f32),
    /// Symplectic's: the dt of the next step (`dt_next`), which the corrector's
    /// reduction decides; the step's own dt is the last step's agreed `dt_next`.
    next: bool,
}

impl Agree {
    pub fn new(link: Arc<Link>) -> Agree {
        let info = declare!("agree", Comm, reads[TimeStep], writes[TimeStep, Stats]);
        Agree {
            info,
            link,
            range: (f32::INFINITY, 0.0),
            next: false,
        }
    }

    /// Symplectic's, after the corrector's reduction: every rank takes the smallest
    /// `dt_next`. The predictor's reduction records the step's dt, already agreed.
    pub fn next(link: Arc<Link>) -> Agree {
        let info = declare!("agree", Comm, reads[TimeStepNext], writes[TimeStepNext]);
        Agree {
            info,
            link,
            range: (f32::INFINITY, 0.0),
            next: true,
        }
    }
}

impl System for Agree {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        if self.next {
            let next = v.dt_next.get_mut();
            *next = self.link.comm.min_f32(*next);
            return Ok(());
        }
        let dt = v.dt.get_mut();
        *dt = self.link.comm.min_f32(*dt);
        self.range = (self.range.0.min(*dt), self.range.1.max(*dt));
        let stats = v.stats.get_mut();
        (stats.dt_min, stats.dt_max) = self.range;
        Ok(())
    }
}
