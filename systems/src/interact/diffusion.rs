use sluice_engine::scene::DiffusionKind;

/// What a density-diffusion variant takes, as DualSPHysics 5.4 does it (PHYSICS.md,
/// "Density diffusion"): which pairs enter a fluid particle's sum and whether the
/// hydrostatic part of the density difference is removed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DiffusionRule {
    /// A fluid particle with any boundary neighbour within 2h gets no diffusion at all
    /// (the sums then are those of the 2011 scheme).
    pub none_near_walls: bool,
    /// Fluid-boundary pairs enter the sum; else fluid-fluid pairs only.
    pub boundary_pairs: bool,
    /// Fourtakas et al.'s hydrostatic correction of the density difference.
    pub hydrostatic: bool,
}

impl DiffusionRule {
    /// The rule of `kind` with the scene's boundary condition: `modified_boundary` is
    /// whether the walls are mDBC (`boundary: Modified`), whose boundary densities are
    /// the fluid's, extrapolated, so Molteni-Colagrossi may diffuse across them; dynamic
    /// boundary particles' densities are not the fluid's (they are compressed to hold
    /// the fluid off), and diffusing toward them would pull the fluid into the wall.
    pub fn of(kind: DiffusionKind, modified_boundary: bool) -> DiffusionRule {
        match kind {
            DiffusionKind::MolteniColagrossi => DiffusionRule {
                none_near_walls: !modified_boundary,
                boundary_pairs: modified_boundary,
                hydrostatic: false,
            },
            DiffusionKind::Fourtakas => DiffusionRule {
                none_near_walls: true,
                boundary_pairs: false,
                hydrostatic: true,
            },
            DiffusionKind::FourtakasFull => DiffusionRule {
                none_near_walls: false,
                boundary_pairs: false,
                hydrostatic: true,
            },
        }
    }

    /// The rule as `shaders/interact.wgsl` reads it from its `Sweep` uniform: bit 0 on,
    /// bit 1 `none_near_walls`, bit 2 `boundary_pairs`, bit 3 `hydrostatic`.
    pub fn bits(rule: Option<DiffusionRule>) -> u32 {
        rule.map_or(0, |r| {
            1 | (r.none_near_walls as u32) << 1
                | (r.boundary_pairs as u32) << 2
                | (r.hydrostatic as u32) << 3
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_take_the_pairs_physics_md_gives_them() {
        use DiffusionKind::*;
        for modified in [false, true] {
            let f = DiffusionRule::of(Fourtakas, modified);
            assert!(f.none_near_walls && !f.boundary_pairs && f.hydrostatic);
            let full = DiffusionRule::of(FourtakasFull, modified);
            assert!(!full.none_near_walls && !full.boundary_pairs && full.hydrostatic);
        }
        let mc = DiffusionRule::of(MolteniColagrossi, false);
        assert!(mc.none_near_walls && !mc.boundary_pairs && !mc.hydrostatic);
        let mc = DiffusionRule::of(MolteniColagrossi, true);
        assert!(!mc.none_near_walls && mc.boundary_pairs && !mc.hydrostatic);
        assert_eq!(DiffusionRule::bits(None), 0);
        assert_eq!(DiffusionRule::bits(Some(mc)), 0b0101);
        assert_eq!(
            DiffusionRule::bits(Some(DiffusionRule::of(Fourtakas, false))),
            0b1011
        );
    }
}
