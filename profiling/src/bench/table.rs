use std::fmt::Write;

use super::case::Case;

/// The table's header and rule; `overhead` adds the layer's cost as a column.
pub fn header(overhead: bool) -> String {
    let mut t = "| backend | threads | lanes | particles | dp | steps | wall s | steps/s | PIPS | vs cpu | peak MB | B/particle |".to_owned();
    let mut rule = "|---|---|---|---|---|---|---|---|---|---|---|---|".to_owned();
    if overhead {
        t.push_str(" layer cost |");
        rule.push_str("---|");
    }
    format!("{t}\n{rule}")
}

pub fn row(c: &Case, overhead: bool) -> String {
    let mut t = format!(
        "| {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.3e} | {} | {} | {} |",
        c.backend,
        c.run.threads,
        c.run.lanes,
        c.particles,
        c.run.dp,
        c.run.rate.steps,
        c.run.rate.wall_s,
        c.run.rate.steps_per_s,
        c.run.rate.pips,
        c.speedup_vs_cpu
            .map_or("-".to_owned(), |s| format!("{s:.2}x")),
        c.run
            .peak_rss_bytes
            .map_or("-".to_owned(), |b| format!("{:.1}", b as f64 / 1e6)),
        c.run
            .bytes_per_particle
            .map_or("-".to_owned(), |b| format!("{b:.0}")),
    );
    if overhead {
        let _ = write!(
            t,
            " {} |",
            c.profiler_overhead_pct
                .map_or("-".to_owned(), |p| format!("{p:+.2}%"))
        );
    }
    t
}

/// `bench.md`: the header and a row per case.
pub fn table(cases: &[Case], overhead: bool) -> String {
    let mut t = header(overhead);
    for c in cases {
        t.push('\n');
        t.push_str(&row(c, overhead));
    }
    t.push('\n');
    t
}
