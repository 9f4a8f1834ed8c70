use std::sync::Arc;

use glam::Vec3;
use sluice_engine::{StepError, System, SystemInfo, View, declare};

use crate::link::Link;

/// Screen: zeroes the halo's acceleration and viscous maximum before `reduce`, so that
/// a rank's dt comes from its own particles alone (the halo's rates miss the neighbours
/// beyond it; its velocities are true, and the largest over every rank is the global
/// one either way). `agree` then takes the smallest dt over the ranks.
pub struct Screen {
    info: SystemInfo,
    link: Arc<Link>,
}

impl Screen {
    pub fn new(link: Arc<Link>) -> Screen {
        let info = declare!("screen", Comm, reads [Order], writes [Acceleration, ViscMax]);
        Screen { info, link }
    }
}

impl System for Screen {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let order = v.order.get();
        let halo: Vec<usize> = (0..v.len)
            .filter(|&i| self.link.is_halo(order[i]))
            .collect();
        let acc = v.acc.get_mut();
        for &i in &halo {
            acc[i] = Vec3::ZERO;
        }
        let visc = v.visc_max.get_mut();
        for &i in &halo {
            visc[i] = 0.0;
        }
        Ok(())
    }
}
