//! What a stress run measures of the fluid at a sample: energy, density variation,
//! speed, centre of mass; and at the end, the pressure of a column at rest against
//! hydrostatics.

use sluice_engine::{Kind, Params, SimState};

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A particle column's vector, in f64.
fn wide(v: [f32; 3]) -> V3 {
    v.map(f64::from)
}

/// The fluid at one instant. Energies are per unit depth in 2D (J/m), as the particle
/// mass rho0 dp^2 is.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub time: f64,
    pub kinetic: f64,
    /// m |g| times the height above the domain's floor (the lowest point along g).
    pub potential: f64,
    /// Largest |rho/rho0 - 1| over fluid particles.
    pub density_variation: f64,
    pub max_speed: f64,
    /// Centre of mass of the fluid (None without fluid).
    pub com: Option<V3>,
    pub fluid: usize,
}

impl Sample {
    pub fn energy(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// The distance between two points.
pub fn distance(a: V3, b: V3) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    dot(d, d).sqrt()
}

/// Samples the fluid of a state whose host columns are current (after `sync`). Sums
/// are in f64: a hundred thousand f32 terms would lose the small changes looked for.
pub fn sample(s: &SimState) -> Sample {
    let p = &s.particles;
    let prm = &s.params;
    let g = wide([prm.gravity[0], prm.gravity[1], prm.gravity[2]]);
    let floor = lowest_along(g, prm);
    let m = prm.mass as f64;
    let rho0 = prm.rho0 as f64;
    let (mut kinetic, mut potential, mut variation, mut speed2) = (0.0, 0.0, 0.0f64, 0.0f64);
    let mut com = [0.0; 3];
    let mut fluid = 0usize;
    for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::FLUID) {
        let v = wide(p.vel[i].to_array());
        let r = wide(p.pos[i].to_array());
        kinetic += 0.5 * m * dot(v, v);
        potential -= m * dot(g, [r[0] - floor[0], r[1] - floor[1], r[2] - floor[2]]);
        variation = variation.max((p.rho[i] as f64 / rho0 - 1.0).abs());
        speed2 = speed2.max(dot(v, v));
        for a in 0..3 {
            com[a] += r[a];
        }
        fluid += 1;
    }
    Sample {
        time: s.time,
        kinetic,
        potential,
        density_variation: variation,
        max_speed: speed2.sqrt(),
        com: (fluid > 0).then(|| com.map(|c| c / fluid as f64)),
        fluid,
    }
}

/// The corner of the domain lowest along gravity: heights are measured from it, so the
/// potential energy of fluid inside the domain is never negative.
fn lowest_along(g: V3, p: &Params) -> V3 {
    std::array::from_fn(|a| {
        f64::from(if g[a] > 0.0 {
            p.domain_max[a]
        } else {
            p.domain_min[a]
        })
    })
}

/// The fluid's extent at the start, which the pressure bands are cut from.
#[derive(Clone, Copy, Debug)]
pub struct Column {
    pub min: [f32; 3],
    pub max: [f32; 3],
}

impl Column {
    pub fn of(s: &SimState) -> Option<Column> {
        let p = &s.particles;
        let fluid = (0..p.len()).filter(|&i| p.kind[i] == Kind::FLUID);
        let (min, max) = fluid.fold(
            ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
            |(lo, hi), i| {
                let r = p.pos[i].to_array();
                (
                    std::array::from_fn(|a| lo[a].min(r[a])),
                    std::array::from_fn(|a| hi[a].max(r[a])),
                )
            },
        );
        (min[0] <= max[0]).then_some(Column { min, max })
    }
}

/// Hydrostatic errors of a column at rest: (mid-depth, lowest row), each the relative
/// error of the mean pressure of the fluid particles in a band one dp thick, in the
/// middle half of the column's width (away from the side walls), against rho0 |g| d.
/// The depth d is measured from the free surface, half a dp above the top row as the
/// lattice places it. None where a band holds no particle or there is no gravity.
pub fn hydrostatic_errors(s: &SimState, column: &Column) -> (Option<f64>, Option<f64>) {
    let prm = &s.params;
    let up = prm.dim as usize - 1;
    let g = (prm.gravity[up] as f64).abs();
    if g == 0.0 {
        return (None, None);
    }
    let dp = prm.dp;
    let surface = column.max[up] + 0.5 * dp;
    let bottom = column.min[up];
    let band = |centre: f32| -> Option<f64> {
        let p = &s.particles;
        let (mut press, mut depth, mut n) = (0.0f64, 0.0f64, 0usize);
        for i in 0..p.len() {
            let r = p.pos[i].to_array();
            let inside = p.kind[i] == Kind::FLUID
                && (r[up] - centre).abs() <= 0.5 * dp
                && (0..up).all(|a| {
                    let w = column.max[a] - column.min[a];
                    r[a] >= column.min[a] + 0.25 * w && r[a] <= column.max[a] - 0.25 * w
                });
            if inside {
                press += p.press[i] as f64;
                depth += (surface - r[up]) as f64;
                n += 1;
            }
        }
        (n > 0).then(|| {
            let reference = prm.rho0 as f64 * g * depth / n as f64;
            (press / n as f64 - reference).abs() / reference
        })
    };
    (band(0.5 * (surface + bottom)), band(bottom))
}
