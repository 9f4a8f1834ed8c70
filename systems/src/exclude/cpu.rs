use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::{ExclusionReason, Params};

/// The fluid particles to exclude (index into the given columns, reason), in index
/// order.
pub fn exclude(
    p: &Params,
    pos: &[Vec3],
    vel: &[Vec3],
    rho: &[f32],
) -> Vec<(usize, ExclusionReason)> {
    let min = Vec3::from_slice(&p.domain_min[..3]);
    let max = Vec3::from_slice(&p.domain_max[..3]);
    (0..pos.len())
        .into_par_iter()
        .filter_map(|i| {
            let (r, v, d) = (pos[i], vel[i], rho[i]);
            let reason = if !(r.is_finite() && v.is_finite() && d.is_finite()) {
                ExclusionReason::NonFinite
            } else if r.cmplt(min).any() || r.cmpgt(max).any() {
                ExclusionReason::OutOfDomain(r.to_array())
            } else if d < p.rho_min || d > p.rho_max {
                ExclusionReason::Density(d)
            } else {
                return None;
            };
            Some((i, reason))
        })
        .collect()
}
