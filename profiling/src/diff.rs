//! Two profiles side by side: per-system and per-category ratios.

use std::fmt::Write;

use crate::report::Report;

/// A markdown table of B against A: mean time per step of each row, B/A, and the same
/// for categories and whole steps. Rows present in one profile only are listed with
/// a dash on the other side, so a system a pipeline dropped shows as dropped.
pub fn diff_table(a: &Report, b: &Report, a_name: &str, b_name: &str) -> String {
    let mut t = String::new();
    let ms = |s: f64| s * 1e3;
    let ratio = |x: Option<f64>, y: Option<f64>| match (x, y) {
        (Some(x), Some(y)) if x > 0.0 => format!("{:.2}", y / x),
        _ => "-".to_owned(),
    };
    let cell = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{:.3}", ms(v)));
    let _ = writeln!(t, "A: {a_name}\nB: {b_name}\n");
    let _ = writeln!(
        t,
        "particles: A {} / B {}; steps/s: A {:.2} / B {:.2} (B/A {:.2})\n",
        a.scene.particles,
        b.scene.particles,
        a.run.steps_per_s,
        b.run.steps_per_s,
        b.run.steps_per_s / a.run.steps_per_s
    );
    let _ = writeln!(t, "| row | A ms/step | B ms/step | B/A |");
    let _ = writeln!(t, "|---|---|---|---|");
    let (sa, sb) = (Some(a.step.mean_s), Some(b.step.mean_s));
    let _ = writeln!(
        t,
        "| step | {} | {} | {} |",
        cell(sa),
        cell(sb),
        ratio(sa, sb)
    );
    let mut cats: Vec<&str> = a.categories.iter().map(|c| c.name.as_str()).collect();
    for c in &b.categories {
        if !cats.contains(&c.name.as_str()) {
            cats.push(&c.name);
        }
    }
    let cat = |r: &Report, n: &str| {
        r.categories
            .iter()
            .find(|c| c.name == n)
            .map(|c| c.host.total_s / r.run.steps.max(1) as f64)
    };
    for c in cats {
        let (x, y) = (cat(a, c), cat(b, c));
        let _ = writeln!(
            t,
            "| {c} (all) | {} | {} | {} |",
            cell(x),
            cell(y),
            ratio(x, y)
        );
    }
    let mut names: Vec<&str> = a.systems.iter().map(|s| s.name.as_str()).collect();
    for s in &b.systems {
        if !names.contains(&s.name.as_str()) {
            names.push(&s.name);
        }
    }
    // Per step of the run, not per step the row ran in, so rare rows compare fairly.
    let per_step = |r: &Report, n: &str| {
        r.system(n)
            .map(|s| s.host.total_s / r.run.steps.max(1) as f64)
    };
    fn backend<'r>(r: &'r Report, n: &str) -> &'r str {
        r.system(n).map_or("-", |s| s.backend.as_str())
    }
    for n in names {
        let (x, y) = (per_step(a, n), per_step(b, n));
        let _ = writeln!(
            t,
            "| {n} ({} / {}) | {} | {} | {} |",
            backend(a, n),
            backend(b, n),
            cell(x),
            cell(y),
            ratio(x, y)
        );
    }
    t
}
