//! The rules on the scene's own fields, each field alone or against the others, before
//! anything is derived from them. Every error names the field, its value and what was
//! expected.

use std::path::Path;

use crate::error::SceneError;
use crate::scene::model::{Body, BoundaryKind, Integrator, Resolution, Scene};

pub(in crate::scene) fn invalid(
    path: &Path,
    field: impl Into<String>,
    value: impl std::fmt::Debug,
    expected: impl Into<String>,
) -> SceneError {
    SceneError::Invalid {
        path: path.to_owned(),
        at: None,
        field: field.into(),
        value: format!("{value:?}"),
        expected: expected.into(),
    }
}

fn check_vector(path: &Path, field: &str, v: &[f32], dim: usize) -> Result<(), SceneError> {
    if v.len() != dim {
        return Err(invalid(
            path,
            field,
            v,
            format!("expected {dim} components (the scene's dimension)"),
        ));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(invalid(path, field, v, "expected finite numbers"));
    }
    Ok(())
}

fn check_box(
    path: &Path,
    field: &str,
    min: &[f32],
    max: &[f32],
    dim: usize,
) -> Result<(), SceneError> {
    check_vector(path, &format!("{field}.min"), min, dim)?;
    check_vector(path, &format!("{field}.max"), max, dim)?;
    if let Some(i) = (0..dim).find(|&i| min[i] > max[i]) {
        return Err(invalid(
            path,
            format!("{field}.max"),
            max,
            format!("expected max >= min on axis {i} (min is {min:?})"),
        ));
    }
    Ok(())
}

/// An optional number, named `x` in the message, that must be finite where given.
fn finite_if_given(path: &Path, field: &str, v: Option<f32>, x: &str) -> Result<(), SceneError> {
    match v {
        Some(value) if !value.is_finite() => Err(invalid(
            path,
            field,
            v,
            format!("expected Some({x}) with a finite {x}, or None"),
        )),
        _ => Ok(()),
    }
}

/// Gauge names are column names of `gauges.csv`: no two may share one.
fn unique<'a>(
    names: &mut std::collections::BTreeSet<&'a str>,
    path: &Path,
    field: &str,
    name: &'a str,
) -> Result<(), SceneError> {
    if names.insert(name) {
        Ok(())
    } else {
        Err(invalid(
            path,
            field,
            name,
            "expected a name no other gauge has",
        ))
    }
}

fn non_negative(path: &Path, field: &str, v: f32) -> Result<(), SceneError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(path, field, v, "expected a number >= 0"))
    }
}

fn positive<T: Into<f64> + std::fmt::Debug + Copy>(
    path: &Path,
    field: &str,
    v: T,
) -> Result<(), SceneError> {
    let x: f64 = v.into();
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(invalid(path, field, v, "expected a finite number > 0"))
    }
}

pub(in crate::scene) fn fields(scene: &Scene, path: &Path) -> Result<(), SceneError> {
    if scene.dimension != 2 && scene.dimension != 3 {
        return Err(invalid(
            path,
            "dimension",
            scene.dimension,
            "expected 2 or 3",
        ));
    }
    let dim = scene.dimension as usize;
    check_box(path, "domain", &scene.domain.min, &scene.domain.max, dim)?;
    if let Some(i) = (0..dim).find(|&i| scene.domain.min[i] >= scene.domain.max[i]) {
        return Err(invalid(
            path,
            "domain.max",
            &scene.domain.max,
            format!("expected max > min on axis {i}"),
        ));
    }
    match scene.resolution {
        Resolution::Dp(dp) => positive(path, "resolution.Dp", dp as f64)?,
        Resolution::Particles(n) => {
            if n == 0 {
                return Err(invalid(
                    path,
                    "resolution.Particles",
                    n,
                    "expected at least 1",
                ));
            }
        }
    }
    if scene.bodies.is_empty() {
        return Err(invalid(
            path,
            "bodies",
            "[]",
            "expected at least one Fluid body",
        ));
    }
    for (i, body) in scene.bodies.iter().enumerate() {
        let field = format!("bodies[{i}] ({})", body.kind_name());
        if let Some(v) = body.velocity() {
            check_vector(path, &format!("{field}.velocity"), v, dim)?;
        }
        let Some((min, max)) = body.bounds() else {
            check_points(path, &field, body, scene)?;
            continue;
        };
        check_box(path, &field, min, max, dim)?;
        if !body.is_fluid() && !(1..=16).contains(&body.layers()) {
            return Err(invalid(
                path,
                format!("{field}.layers"),
                body.layers(),
                "expected 1 to 16 layers of boundary particles",
            ));
        }
        for a in 0..dim {
            if min[a] < scene.domain.min[a] || max[a] > scene.domain.max[a] {
                return Err(invalid(
                    path,
                    field,
                    (min, max),
                    format!(
                        "expected the body inside the domain {:?}..{:?} (axis {a})",
                        scene.domain.min, scene.domain.max
                    ),
                ));
            }
        }
    }
    if !scene.bodies.iter().any(|b| b.is_fluid()) {
        return Err(invalid(
            path,
            "bodies",
            "no Fluid body",
            "expected at least one Fluid body",
        ));
    }

    let p = &scene.physics;
    positive(path, "physics.coef_h", p.coef_h)?;
    if let Some(h) = p.h {
        positive(path, "physics.h", h)?;
    }
    positive(path, "physics.rho0", p.rho0)?;
    positive(path, "physics.coef_sound", p.coef_sound)?;
    if let Some(c) = p.sound_speed {
        positive(path, "physics.sound_speed", c)?;
    }
    if let Some(hs) = p.h_swl {
        positive(path, "physics.h_swl", hs)?;
    }
    non_negative(path, "physics.alpha", p.alpha)?;
    if let Some(d) = &p.density_diffusion {
        non_negative(path, "physics.density_diffusion.delta", d.delta)?;
    }
    if !(p.cfl > 0.0 && p.cfl <= 1.0) {
        return Err(invalid(path, "physics.cfl", p.cfl, "expected 0 < cfl <= 1"));
    }
    if let Some(g) = &p.gravity {
        check_vector(path, "physics.gravity", g, dim)?;
    }
    if p.shepard_every == Some(0) {
        return Err(invalid(
            path,
            "physics.shepard_every",
            Some(0u32),
            "expected Some(N) with N >= 1, or None to switch the filter off",
        ));
    }
    if let Some(eps) = p.xsph
        && !(0.0..=1.0).contains(&eps)
    {
        return Err(invalid(
            path,
            "physics.xsph",
            eps,
            "expected 0 <= epsilon <= 1, or None",
        ));
    }
    if p.euler_every.get() == 0 {
        return Err(invalid(
            path,
            "physics.euler_every",
            0,
            "expected at least 1",
        ));
    }
    if let (Integrator::Symplectic, Some(n)) = (p.integrator, p.euler_every.0) {
        return Err(invalid(
            path,
            "physics.euler_every",
            n,
            "expected no euler_every with integrator: Symplectic (it has no Euler \
             step; euler_every applies to Verlet only): leave it out",
        ));
    }
    if p.no_penetration && p.boundary != BoundaryKind::Modified {
        return Err(invalid(
            path,
            "physics.no_penetration",
            true,
            "expected boundary: Modified with no_penetration: true (the correction \
             reads the walls' normals, which only mDBC gives them): set \
             boundary: Modified, or leave no_penetration out",
        ));
    }
    // Finite bounds: the shaders may assume no float is infinite (WGSL allows it).
    if !(p.rho_min.is_finite() && p.rho_max.is_finite()) {
        return Err(invalid(
            path,
            "physics.rho_min/rho_max",
            (p.rho_min, p.rho_max),
            "expected finite densities",
        ));
    }
    if !(p.rho_min < p.rho0 && p.rho0 < p.rho_max) {
        return Err(invalid(
            path,
            "physics.rho_min/rho_max",
            (p.rho_min, p.rho_max),
            format!("expected rho_min < rho0 ({}) < rho_max", p.rho0),
        ));
    }

    let g = &scene.gauges;
    // Checked with no gauges too: a value the scene gives should be one it could use.
    positive(path, "gauges.interval", g.interval)?;
    let mut names = std::collections::BTreeSet::new();
    for (i, h) in g.heights.iter().enumerate() {
        check_vector(path, &format!("gauges.heights[{i}].at"), &h.at, dim - 1)?;
        finite_if_given(path, &format!("gauges.heights[{i}].from"), h.from, "z")?;
        unique(
            &mut names,
            path,
            &format!("gauges.heights[{i}].name"),
            &h.name,
        )?;
    }
    for (i, p) in g.pressures.iter().enumerate() {
        check_vector(path, &format!("gauges.pressures[{i}].at"), &p.at, dim)?;
        check_vector(
            path,
            &format!("gauges.pressures[{i}].normal"),
            &p.normal,
            dim,
        )?;
        finite_if_given(
            path,
            &format!("gauges.pressures[{i}].offset"),
            p.offset,
            "d",
        )?;
        let len = p.normal.iter().map(|x| x * x).sum::<f32>().sqrt();
        if (len - 1.0).abs() > 1e-3 {
            return Err(invalid(
                path,
                format!("gauges.pressures[{i}].normal"),
                &p.normal,
                "expected a unit vector",
            ));
        }
        unique(
            &mut names,
            path,
            &format!("gauges.pressures[{i}].name"),
            &p.name,
        )?;
    }
    for (i, f) in g.forces.iter().enumerate() {
        let field = format!("gauges.forces[{i}].body");
        match scene.bodies.get(f.body) {
            Some(Body::Tank { .. } | Body::Solid { .. }) => {}
            Some(b) => {
                return Err(invalid(
                    path,
                    field,
                    f.body,
                    format!(
                        "expected the index in `bodies` of a Tank or a Solid (bodies[{}] is a {})",
                        f.body,
                        b.kind_name()
                    ),
                ));
            }
            None => {
                return Err(invalid(
                    path,
                    field,
                    f.body,
                    format!(
                        "expected the index in `bodies` (from 0) of a Tank or a Solid; the scene has {} bodies",
                        scene.bodies.len()
                    ),
                ));
            }
        }
        unique(
            &mut names,
            path,
            &format!("gauges.forces[{i}].name"),
            &f.name,
        )?;
    }

    let r = &scene.run;
    positive(path, "run.end_time", r.end_time)?;
    positive(path, "run.output_interval", r.output_interval)?;
    if r.end_time / r.output_interval > 1e6 {
        return Err(invalid(
            path,
            "run.output_interval",
            r.output_interval,
            format!(
                "expected at most a million snapshots over end_time = {} s",
                r.end_time
            ),
        ));
    }
    if !g.is_empty() && r.end_time / g.interval > 1e7 {
        return Err(invalid(
            path,
            "gauges.interval",
            g.interval,
            format!(
                "expected at most 10^7 samples over end_time = {} s",
                r.end_time
            ),
        ));
    }
    non_negative(path, "run.dt_min", r.dt_min)?;
    positive(path, "run.rebalance", r.rebalance)?;
    if let Some(s) = r.checkpoint_every_wall {
        positive(path, "run.checkpoint_every_wall", s)?;
    }
    if let Some(k) = r.keep_checkpoints {
        positive(path, "run.keep_checkpoints", k)?;
    }
    if !(r.max_excluded_fraction >= 0.0 && r.max_excluded_fraction <= 1.0) {
        return Err(invalid(
            path,
            "run.max_excluded_fraction",
            r.max_excluded_fraction,
            "expected a share between 0 and 1",
        ));
    }
    // Without a floor under dt no step is ever clamped, and a limit on them would be a
    // check that cannot fire.
    if r.max_clamped_steps.is_some() && r.dt_min == 0.0 {
        return Err(invalid(
            path,
            "run.max_clamped_steps",
            r.max_clamped_steps,
            "expected a run.dt_min > 0 to count clamped steps against (or None)",
        ));
    }
    Ok(())
}

/// A `Points` body: at least one position, each with the scene's dimension, finite
/// and inside the domain (its faces included).
fn check_points(path: &Path, field: &str, body: &Body, scene: &Scene) -> Result<(), SceneError> {
    let Body::Points { positions, .. } = body else {
        return Ok(());
    };
    let dim = scene.dimension as usize;
    if positions.is_empty() {
        return Err(invalid(
            path,
            format!("{field}.positions"),
            "[]",
            "expected at least one position",
        ));
    }
    for (j, p) in positions.iter().enumerate() {
        let at = format!("{field}.positions[{j}]");
        check_vector(path, &at, p, dim)?;
        if let Some(a) =
            (0..dim).find(|&a| p[a] < scene.domain.min[a] || p[a] > scene.domain.max[a])
        {
            return Err(invalid(
                path,
                at,
                p,
                format!(
                    "expected a point inside the domain {:?}..{:?} (axis {a})",
                    scene.domain.min, scene.domain.max
                ),
            ));
        }
    }
    Ok(())
}
