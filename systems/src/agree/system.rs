use std::sync::Arc;

use sluice_engine::{StepError, System, SystemInfo, View, declare};

use crate::link::Link;

/// Agree: every rank takes the smallest of the ranks' dt, so that all advance by the
/// same step. dt falls as each maximum it is made of rises, so the smallest of the
/// ranks' dt is the dt of the largest maxima: what one process computes over all the
/// particles.
pub struct Agree {
    info: SystemInfo,
    link: Arc<Link>,
}

impl Agree {
    pub fn new(link: Arc<Link>) -> Agree {
        let info = declare!("agree", Comm, reads[TimeStep], writes[TimeStep]);
        Agree { info, link }
    }
}

impl System for Agree {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let dt = v.dt.get_mut();
        *dt = self.link.comm.min_f32(*dt);
        Ok(())
    }
}
