//! The scene format (documented field by field in `scenes/README.md`).
//!
//! Every struct denies unknown fields: a misspelt option is an error, never a default.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub name: String,
    /// 2 or 3. In 2D the vertical axis is y; in 3D it is z.
    pub dimension: u32,
    /// The computational domain; fluid leaving it is excluded.
    pub domain: BoxSpec,
    pub resolution: Resolution,
    #[serde(default)]
    pub physics: Physics,
    pub bodies: Vec<Body>,
    /// Probes sampled during the run (none: no probe system in the pipeline).
    #[serde(default)]
    pub gauges: Gauges,
    pub run: Run,
    /// Where each system runs, as for `--backend` (which replaces it): a default, then
    /// `system=backend` overrides, `"gpu,interact=cpu"`. None: all on the CPU.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backend: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gauges {
    /// Simulated time between samples, seconds.
    pub interval: f64,
    pub heights: Vec<HeightGauge>,
    pub pressures: Vec<PressureGauge>,
    pub forces: Vec<ForceGauge>,
}

impl Default for Gauges {
    fn default() -> Self {
        Gauges {
            interval: 0.001,
            heights: Vec::new(),
            pressures: Vec::new(),
            forces: Vec::new(),
        }
    }
}

impl Gauges {
    pub fn is_empty(&self) -> bool {
        self.heights.is_empty() && self.pressures.is_empty() && self.forces.is_empty()
    }
}

/// A water-height probe: a vertical line at a horizontal position (PHYSICS.md, eq. 5).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HeightGauge {
    pub name: String,
    /// Horizontal position: `[x]` in 2D, `[x, y]` in 3D.
    pub at: Vec<f32>,
    /// Lowest point of the scan, what a dry line reads; default: the lowest fluid
    /// particle at the start.
    #[serde(default)]
    pub from: Option<f32>,
}

/// A pressure sensor on a wall: the boundary-particle interpolation of eq. 8 at `at`, and
/// beside it the kernel average of fluid pressure at `at + offset * normal`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PressureGauge {
    pub name: String,
    pub at: Vec<f32>,
    /// Unit normal of the wall, pointing into the fluid.
    pub normal: Vec<f32>,
    /// Distance off the wall of the fluid-side point; default dp.
    #[serde(default)]
    pub offset: Option<f32>,
}

/// The force the fluid exerts on a wall body, what a designer reads first: the sum over
/// the body's particles of the pair forces of the momentum equation from their fluid
/// neighbours (DualSPHysics' ComputeForces sums the same over a body's particles).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ForceGauge {
    pub name: String,
    /// The body's place in `bodies`, from 0: a `Tank` or a `Solid`.
    pub body: usize,
}

/// An axis-aligned box; `min` and `max` have `dimension` components.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub min: Vec<f32>,
    pub max: Vec<f32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
pub enum Resolution {
    /// Initial particle spacing, metres.
    Dp(f32),
    /// Target number of particles, fluid and boundary together: the dp at which the
    /// lattice holds about n (`scene::dp_for_count`, the rule the bench uses too).
    Particles(u64),
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum Body {
    /// A block of fluid, filled on the lattice of spacing dp; at rest unless `velocity`
    /// gives it a speed (an impact that starts at full speed, with no run-up).
    Fluid {
        min: Vec<f32>,
        max: Vec<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<Vec<f32>>,
    },
    /// Boundary walls of a tank with an open top: the floor and the side walls, on the
    /// box's faces and `layers` deep outwards.
    Tank {
        min: Vec<f32>,
        max: Vec<f32>,
        #[serde(default = "one")]
        layers: u32,
    },
    /// A solid boundary box: particles on its faces, `layers` deep inwards; fluid
    /// inside it is removed.
    Solid {
        min: Vec<f32>,
        max: Vec<f32>,
        #[serde(default = "one")]
        layers: u32,
    },
    /// Fluid particles at the given points, off the lattice and on top of whatever
    /// else is there: the degenerate layouts (two particles at one point, particles on
    /// cell faces and domain edges, a lone particle) that a lattice never makes.
    Points {
        positions: Vec<Vec<f32>>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<Vec<f32>>,
    },
}

fn one() -> u32 {
    1
}

impl Body {
    pub fn kind_name(&self) -> &'static str {
        match self {
            Body::Fluid { .. } => "Fluid",
            Body::Tank { .. } => "Tank",
            Body::Solid { .. } => "Solid",
            Body::Points { .. } => "Points",
        }
    }

    /// The body's box; `None` for `Points`, which has none.
    pub fn bounds(&self) -> Option<(&[f32], &[f32])> {
        match self {
            Body::Fluid { min, max, .. }
            | Body::Tank { min, max, .. }
            | Body::Solid { min, max, .. } => Some((min, max)),
            Body::Points { .. } => None,
        }
    }

    /// Whether the body makes fluid particles (else boundary ones).
    pub fn is_fluid(&self) -> bool {
        matches!(self, Body::Fluid { .. } | Body::Points { .. })
    }

    /// The initial velocity of a fluid body's particles, if it has one.
    pub fn velocity(&self) -> Option<&[f32]> {
        match self {
            Body::Fluid { velocity, .. } | Body::Points { velocity, .. } => velocity.as_deref(),
            Body::Tank { .. } | Body::Solid { .. } => None,
        }
    }

    /// Layers of boundary particles (0 for fluid).
    pub fn layers(&self) -> u32 {
        match self {
            Body::Fluid { .. } | Body::Points { .. } => 0,
            Body::Tank { layers, .. } | Body::Solid { layers, .. } => *layers,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Physics {
    /// h = coef_h sqrt(dim dp^2), unless `h` is given.
    pub coef_h: f32,
    pub h: Option<f32>,
    pub rho0: f32,
    /// c0 = coef_sound sqrt(|g| H_swl), unless `sound_speed` is given.
    pub coef_sound: f32,
    pub sound_speed: Option<f32>,
    /// Still-water height for c0; by default the depth of the fluid lattice.
    pub h_swl: Option<f32>,
    /// Artificial viscosity alpha.
    pub alpha: f32,
    pub cfl: f32,
    /// Defaults to 9.81 m/s^2 down the vertical axis.
    pub gravity: Option<Vec<f32>>,
    /// Shepard density filter every N steps; None: no filter.
    pub shepard_every: Option<u32>,
    /// XSPH epsilon; None: no XSPH.
    pub xsph: Option<f32>,
    /// Euler step every N_s steps (Verlet only).
    pub euler_every: EulerEvery,
    pub rho_min: f32,
    pub rho_max: f32,
    /// A diffusive term in the fluid's continuity equation; None: the 2011 scheme's
    /// continuity, untouched. Not serialised when None, so that the restart fingerprint
    /// of a scene without it is what it was before the option existed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_diffusion: Option<DensityDiffusion>,
    /// How a step advances the state. Not serialised when Verlet, for the same reason.
    #[serde(skip_serializing_if = "Integrator::is_verlet")]
    pub integrator: Integrator,
    /// How boundary particles get their density. Not serialised when Dynamic.
    #[serde(skip_serializing_if = "BoundaryKind::is_dynamic")]
    pub boundary: BoundaryKind,
    /// DualSPHysics 5.4's no-penetration correction of mDBC (its "mDBC2 NoPen"): a
    /// fluid particle closing on the first layer of a wall within 1.25 dp has its
    /// velocity towards the wall reflected (`deflect`). Only with `boundary:
    /// Modified`. Not serialised when off, as the options above.
    #[serde(skip_serializing_if = "is_false")]
    pub no_penetration: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// The boundary condition of the wall particles (PHYSICS.md, "Modified dynamic boundary
/// condition").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
pub enum BoundaryKind {
    /// The 2011 scheme: the boundary's density from its own continuity equation.
    #[default]
    Dynamic,
    /// mDBC (English et al. 2021): the density the fluid has at each particle's ghost
    /// node across the wall, extrapolated back to the particle, before every step.
    Modified,
}

impl BoundaryKind {
    fn is_dynamic(&self) -> bool {
        *self == BoundaryKind::Dynamic
    }
}

/// Density diffusion (delta-SPH, PHYSICS.md "Beyond the 2011 scheme").
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DensityDiffusion {
    pub kind: DiffusionKind,
    /// delta of the term's coefficient 2 delta h c0 (0.1 in DualSPHysics' examples).
    pub delta: f32,
}

/// Which density difference drives the diffusion and which pairs take part near walls.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
pub enum DiffusionKind {
    /// Molteni & Colagrossi 2009 (DualSPHysics' "DDT"): the raw density difference.
    MolteniColagrossi,
    /// Fourtakas et al. 2019 ("DDT2"): the difference less its hydrostatic part; a
    /// fluid particle with a boundary neighbour within 2h gets none.
    Fourtakas,
    /// Fourtakas et al. 2019 ("DDT2Full"): as `Fourtakas`, but every fluid particle
    /// takes its fluid-fluid pairs, whatever walls are near.
    FourtakasFull,
}

/// The time integration scheme (PHYSICS.md, "Time stepping" and "Symplectic
/// position-Verlet").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
pub enum Integrator {
    /// The 2011 scheme: Verlet with an Euler step every `euler_every` steps.
    #[default]
    Verlet,
    /// Predictor-corrector, two interaction sweeps a step, no Euler step.
    Symplectic,
}

impl Integrator {
    fn is_verlet(&self) -> bool {
        *self == Integrator::Verlet
    }
}

/// `physics.euler_every` as the scene gave it: `None` when it is not set, so that a
/// Symplectic scene that sets it can be told apart (an error: it has no Euler step).
/// Compared and written as the value Verlet uses (40 when not set), so that a scene, a
/// checkpoint's fingerprint or a validation record written before it could be left
/// out is still the same scene.
#[derive(Clone, Copy, Debug, Default)]
pub struct EulerEvery(pub Option<u32>);

impl EulerEvery {
    /// N_s when the scene does not set it.
    pub const DEFAULT: u32 = 40;

    /// The N_s Verlet uses.
    pub fn get(self) -> u32 {
        self.0.unwrap_or(Self::DEFAULT)
    }
}

impl PartialEq for EulerEvery {
    fn eq(&self, other: &Self) -> bool {
        self.get() == other.get()
    }
}

impl Serialize for EulerEvery {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u32(self.get())
    }
}

impl<'de> Deserialize<'de> for EulerEvery {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        u32::deserialize(d).map(|n| EulerEvery(Some(n)))
    }
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            coef_h: 1.0,
            h: None,
            rho0: 1000.0,
            coef_sound: 20.0,
            sound_speed: None,
            h_swl: None,
            alpha: 0.01,
            cfl: 0.2,
            gravity: None,
            shepard_every: Some(30),
            xsph: Some(0.5),
            euler_every: EulerEvery(None),
            rho_min: 700.0,
            rho_max: 1300.0,
            density_diffusion: None,
            integrator: Integrator::Verlet,
            boundary: BoundaryKind::Dynamic,
            no_penetration: false,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// Simulated time to reach, seconds.
    pub end_time: f64,
    /// Simulated time between snapshots, seconds.
    #[serde(default = "default_output_interval")]
    pub output_interval: f64,
    /// Output folder; default `out/<name>`.
    #[serde(default)]
    pub output: Option<PathBuf>,
    /// Lower bound on dt, seconds (0: none).
    #[serde(default)]
    pub dt_min: f32,
    /// The run fails once more than this share of the fluid has been excluded.
    #[serde(default = "default_max_excluded_fraction")]
    pub max_excluded_fraction: f64,
    /// The run fails once more steps than this have had their dt raised to `dt_min`:
    /// a few clamped steps ride out a transient, many mean the scheme is being forced
    /// past its stable step. None: no limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_clamped_steps: Option<u64>,
    /// A distributed run cuts the domain again once its busiest rank carries this share
    /// more load than the mean (0.1: 10% more; `decompose::wall_cost` weighs the walls).
    #[serde(default = "default_rebalance")]
    pub rebalance: f32,
    /// A distributed run splits the halo's refresh before each sweep around it: the
    /// messages are posted, the interior interacts while they travel, and the cut
    /// layers wait for them. Off by default: between ranks on one machine the wire
    /// takes a few hundredths of a percent of a step, so there is nothing to hide, and
    /// 2-rank runs measured no difference beyond the machine's noise; it is for ranks
    /// whose transfers are long against their work (`docs/distributed.md`, "Sends
    /// overlapped with the interior").
    #[serde(default)]
    pub overlap: bool,
    /// Also a checkpoint whenever this many wall seconds have passed since the last,
    /// for a scheduler that kills a job at its time limit without a warning signal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every_wall: Option<f64>,
    /// Keep this many of the newest checkpoints (`checkpoint_<step>.bin` beside the
    /// last, `checkpoint.bin`), so that one found damaged is not the only one. None:
    /// the last alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub keep_checkpoints: Option<u32>,
}

fn default_rebalance() -> f32 {
    crate::decompose::DEFAULT_REBALANCE
}

fn default_output_interval() -> f64 {
    0.01
}

fn default_max_excluded_fraction() -> f64 {
    0.1
}

impl Scene {
    pub fn output_dir(&self) -> PathBuf {
        self.run
            .output
            .clone()
            .unwrap_or_else(|| PathBuf::from("out").join(&self.name))
    }
}
