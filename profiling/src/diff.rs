//! Two profiles side by side: per-system and per-category ratios.

use std::fmt::Write;

use crate::report::Report;

/// A markdown table of B against A: mean time per step of each row, B/A, and the same
/// for categories and whole steps. Rows present in one profile only are listed with
/// a dash on the other side, so a system a pipeline dropped shows as dropped.
pub fn diff_table<'a>(a: &'a Report, b: &'a Report, a_name: &str, b_name: &str) -> String {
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
        a.run.rate.steps_per_s,
        b.run.rate.steps_per_s,
        b.run.rate.steps_per_s / a.run.rate.steps_per_s
    );
    let _ = writeln!(t, "| row | A ms/step | B ms/step | B/A |");
    let _ = writeln!(t, "|---|---|---|---|");
    let mut line = |label: &str, (x, y): (Option<f64>, Option<f64>)| {
        let _ = writeln!(
            t,
            "| {label} | {} | {} | {} |",
            cell(x),
            cell(y),
            ratio(x, y)
        );
    };
    line("step", (Some(a.step.mean_s), Some(b.step.mean_s)));
    let cat = |r: &Report, n: &str| {
        r.categories
            .iter()
            .find(|c| c.name == n)
            .map(|c| c.time.host.total_s / r.run.rate.steps.max(1) as f64)
    };
    let names = |r: &'a Report| r.categories.iter().map(|c| c.name.as_str());
    for c in union(names(a), names(b)) {
        line(&format!("{c} (all)"), (cat(a, c), cat(b, c)));
    }
    // Per step of the run, not per step the row ran in, so rare rows compare fairly.
    let per_step = |r: &Report, n: &str| {
        r.system(n)
            .map(|s| s.time.host.total_s / r.run.rate.steps.max(1) as f64)
    };
    fn backend<'r>(r: &'r Report, n: &str) -> &'r str {
        r.system(n).map_or("-", |s| s.backend.as_str())
    }
    let names = |r: &'a Report| r.systems.iter().map(|s| s.name.as_str());
    for n in union(names(a), names(b)) {
        let label = format!("{n} ({} / {})", backend(a, n), backend(b, n));
        line(&label, (per_step(a, n), per_step(b, n)));
    }
    t
}

/// A's names, then those only B has.
fn union<'r>(a: impl Iterator<Item = &'r str>, b: impl Iterator<Item = &'r str>) -> Vec<&'r str> {
    let mut out: Vec<&str> = a.collect();
    for n in b {
        if !out.contains(&n) {
            out.push(n);
        }
    }
    out
}
