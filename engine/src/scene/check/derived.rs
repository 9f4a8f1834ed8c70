//! The rules on what the stages derive from valid fields: the lattice's and the grid's
//! sizes, which bound memory and keep indices in range, and the constants f32 must
//! hold. Each error names the field to change, which is not always the one whose value
//! overflowed (a tiny dp is what makes the grid too large).

use std::path::Path;

use super::input::invalid;
use crate::error::SceneError;
use crate::params::Params;
use crate::particles::Particles;
use crate::scene::model::Scene;

/// The most lattice points the bodies' boxes may span, walls' layers included, and so
/// the most particles a scene can make: particle ids and the sort's permutation are
/// u32, and the builder visits every point of every box. 2^31 keeps the ids clear of
/// u32's end; a machine's memory gives out long before (189 bytes a particle, about
/// 400 GB here), and a real scene is far below it (SPHERIC Test 2 with a million
/// particles spans 5.2e6 points).
pub const MAX_LATTICE_POINTS: u64 = 1 << 31;

/// The most cells the grid may have: sort keys are u32 and there are 2 ncells + 1 of
/// them (`Grid::nkeys`), so 2^31 cells would wrap; 2^30 keeps the last key in range
/// with the cell table at 8 GiB, while SPHERIC Test 2 with a million particles has
/// 1.5e6 cells.
pub const MAX_CELLS: u64 = 1 << 30;

/// Bounding the domain's span in lattice points bounds every lattice index: a body
/// lies inside the domain, and an f32 coordinate is at most 2^24 times the smallest
/// nonzero span it can have with another, so no index reaches 2^55 and the i64
/// arithmetic on them cannot overflow.
pub(in crate::scene) fn domain_span(scene: &Scene, path: &Path, dp: f32) -> Result<(), SceneError> {
    for a in 0..scene.dimension as usize {
        let span = (scene.domain.max[a] as f64 - scene.domain.min[a] as f64) / dp as f64;
        if span > MAX_LATTICE_POINTS as f64 {
            return Err(invalid(
                path,
                "resolution",
                dp,
                format!(
                    "dp is too small for the domain: it spans {span:.2e} lattice points along \
                     axis {a}, over the limit of 2^31; expected a larger dp"
                ),
            ));
        }
    }
    Ok(())
}

/// `outside`: the first body whose walls' layers reach past the domain, if any.
pub(in crate::scene) fn walls_inside(
    scene: &Scene,
    path: &Path,
    dp: f32,
    outside: Option<usize>,
) -> Result<(), SceneError> {
    let Some(i) = outside else { return Ok(()) };
    let body = &scene.bodies[i];
    Err(invalid(
        path,
        format!("bodies[{i}] ({}).layers", body.kind_name()),
        body.layers(),
        format!(
            "expected walls inside the domain: {} layers at dp = {dp:?} reach past {:?}..{:?}",
            body.layers(),
            scene.domain.min,
            scene.domain.max
        ),
    ))
}

pub(in crate::scene) fn lattice_points(
    path: &Path,
    dp: f32,
    total: u128,
) -> Result<(), SceneError> {
    if total > MAX_LATTICE_POINTS as u128 {
        return Err(invalid(
            path,
            "resolution",
            dp,
            format!(
                "dp is too small: the bodies span {:.2e} lattice points, over the limit of \
                 2^31 (particle ids are u32); expected a larger dp",
                total as f64
            ),
        ));
    }
    Ok(())
}

/// A given h is checked with the fields: only coef_h sqrt(dim dp^2) can overflow or
/// underflow, and where dim dp^2 already does, dp is what to change.
pub(in crate::scene) fn smoothing_length(
    scene: &Scene,
    path: &Path,
    dp: f32,
    h: f32,
) -> Result<(), SceneError> {
    if h.is_finite() && h > 0.0 {
        return Ok(());
    }
    let dp2 = scene.dimension as f32 * dp * dp;
    if !(dp2.is_finite() && dp2 > 0.0) {
        return Err(invalid(
            path,
            "resolution",
            dp,
            format!("expected a dp whose square f32 can hold (dim dp^2 is {dp2:?})"),
        ));
    }
    let coef_h = scene.physics.coef_h;
    Err(invalid(
        path,
        "physics.coef_h",
        coef_h,
        format!(
            "expected a coef_h that gives a finite h > 0 at dp = {dp:?}: \
             h = coef_h sqrt(dim dp^2) is {h:?}"
        ),
    ))
}

/// The neighbour-list grid: at least one cell of side 2h along every axis (`short_axis`
/// is the first that is narrower), and few enough for u32 sort keys.
pub(in crate::scene) fn grid(
    scene: &Scene,
    path: &Path,
    support: f32,
    short_axis: Option<usize>,
    (cells, side): (f64, f32),
) -> Result<(), SceneError> {
    let domain = (&scene.domain.min, &scene.domain.max);
    if let Some(a) = short_axis {
        return Err(invalid(
            path,
            "domain",
            domain,
            format!("expected at least one cell (2h = {support:?} m) along axis {a}"),
        ));
    }
    if cells > MAX_CELLS as f64 {
        return Err(invalid(
            path,
            "domain",
            domain,
            format!(
                "expected a domain of at most 2^30 cells (sort keys are u32): it has \
                 {cells:.3e} of side {side:?} m"
            ),
        ));
    }
    Ok(())
}

pub(in crate::scene) fn bodies_hold_particles(
    scene: &Scene,
    path: &Path,
    dp: f32,
    per_body: &[usize],
) -> Result<(), SceneError> {
    let Some(i) = per_body.iter().position(|&c| c == 0) else {
        return Ok(());
    };
    let (min, max) = scene.bodies[i].bounds().unwrap_or_default();
    Err(invalid(
        path,
        format!("bodies[{i}] ({})", scene.bodies[i].kind_name()),
        (min, max),
        format!("expected a body that holds particles at dp = {dp:?} (it yields none)"),
    ))
}

/// A given speed of sound is checked with the fields: only the derived one can be 0
/// (no vertical gravity) or overflow.
pub(in crate::scene) fn sound_speed(
    scene: &Scene,
    path: &Path,
    c0: f32,
    g_down: f32,
    h_swl: f32,
) -> Result<(), SceneError> {
    let phys = &scene.physics;
    if c0 == 0.0 {
        return Err(invalid(
            path,
            "physics.sound_speed",
            phys.sound_speed,
            "expected a speed of sound: without vertical gravity c0 = coef_sound sqrt(g H_swl) is 0",
        ));
    }
    if !c0.is_finite() {
        return Err(invalid(
            path,
            "physics.coef_sound",
            phys.coef_sound,
            format!(
                "expected a finite speed of sound: c0 = coef_sound sqrt(g H_swl) is {c0:?} \
                 (g = {g_down:?} m/s^2, H_swl = {h_swl:?} m)"
            ),
        ));
    }
    Ok(())
}

/// Derived constants that valid inputs can still push out of f32's range (c0 = 1e20 m/s
/// gives B = inf): the first step would turn them into NaN, far from the field that
/// caused it.
pub(in crate::scene) fn params(p: &Params, scene: &Scene, path: &Path) -> Result<(), SceneError> {
    let phys = &scene.physics;
    let fine = |x: f32| x.is_finite() && x > 0.0;
    if !(fine(p.mass) && fine(p.inv_rho0)) {
        return Err(invalid(
            path,
            "physics.rho0",
            phys.rho0,
            format!(
                "expected a density whose particle mass rho0 dp^{} f32 can hold: at dp = {:?} \
                 m = {:?} kg and 1/rho0 = {:?}",
                p.dim, p.dp, p.mass, p.inv_rho0
            ),
        ));
    }
    if !fine(p.tait_b) {
        let (field, value) = set_by(
            ("physics.sound_speed", phys.sound_speed),
            ("physics.coef_sound", phys.coef_sound),
        );
        return Err(invalid(
            path,
            field,
            value,
            format!(
                "expected a speed of sound whose Tait B = c0^2 rho0 / 7 f32 can hold: \
                 c0 = {:?} m/s gives B = {:?} Pa",
                p.c0, p.tait_b
            ),
        ));
    }
    if !(fine(p.kernel_w) && p.kernel_f.is_finite() && p.kernel_f < 0.0 && fine(p.eta2)) {
        let (field, value) = set_by(("physics.h", phys.h), ("physics.coef_h", phys.coef_h));
        return Err(invalid(
            path,
            field,
            value,
            format!(
                "expected a smoothing length whose kernel constants f32 can hold: h = {:?} m \
                 gives alpha_D = {:?}, -5 alpha_D / h^2 = {:?}, eta^2 = {:?}",
                p.h, p.kernel_w, p.kernel_f, p.eta2
            ),
        ));
    }
    Ok(())
}

/// The field that sets a derived value, and its value: the value itself where the scene
/// gives it, else the coefficient it is derived with.
fn set_by(
    given: (&'static str, Option<f32>),
    coefficient: (&'static str, f32),
) -> (&'static str, f32) {
    match given {
        (field, Some(v)) => (field, v),
        (_, None) => coefficient,
    }
}

pub(in crate::scene) fn probe_point(
    path: &Path,
    i: usize,
    offset: Option<f32>,
    fluid_at: glam::Vec3,
) -> Result<(), SceneError> {
    if fluid_at.is_finite() {
        return Ok(());
    }
    Err(invalid(
        path,
        format!("gauges.pressures[{i}].offset"),
        offset,
        format!("expected a fluid-side point f32 can hold: at + offset normal is {fluid_at}"),
    ))
}

/// What the allocator refused: a scene under the limits can still ask for more memory
/// than the machine has.
pub(in crate::scene) fn out_of_memory(
    path: &Path,
    dp: f32,
    n: usize,
    keys: usize,
    e: std::collections::TryReserveError,
) -> SceneError {
    invalid(
        path,
        "resolution",
        dp,
        format!(
            "expected a dp whose particles fit in memory: {n} particles and {keys} cell \
             keys could not be allocated ({e})"
        ),
    )
}

/// The hydrostatic start can overflow f32 where the fields cannot tell it (a deep tank
/// under strong gravity); it is known only once the particles hold it.
pub(in crate::scene) fn hydrostatic_start(
    scene: &Scene,
    path: &Path,
    particles: &Particles,
    params: &Params,
    gravity: &[f32],
) -> Result<(), SceneError> {
    let Some(i) = (0..particles.len())
        .find(|&i| !(particles.rho[i].is_finite() && particles.press[i].is_finite()))
    else {
        return Ok(());
    };
    Err(invalid(
        path,
        "physics.gravity",
        gravity,
        format!(
            "expected a hydrostatic start that f32 can hold: particle {i} at {} starts \
             with rho = {:?}, p = {:?} (rho0 = {:?} kg/m^3, B = {:?} Pa)",
            particles.pos[i],
            particles.rho[i],
            particles.press[i],
            scene.physics.rho0,
            params.tait_b
        ),
    ))
}
