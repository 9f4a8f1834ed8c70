//! The scaling chart: steps/s, PIPS and the speed-up over the CPU against particle
//! count, one line per pipeline and thread count.

use plotters::prelude::*;

use super::case::Case;
use crate::chart::{Drawn, legend, render};

type Series = Vec<(String, Vec<(f64, f64)>)>;

/// One series per (backend, threads), points sorted by particle count.
fn series(cases: &[Case], y: impl Fn(&Case) -> Option<f64>) -> Series {
    let mut out: Series = Vec::new();
    for c in cases {
        let Some(v) = y(c).filter(|v| v.is_finite() && *v > 0.0) else {
            continue;
        };
        let name = format!("{} ({} threads)", c.backend, c.run.threads);
        let point = (c.particles as f64, v);
        match out.iter_mut().find(|s| s.0 == name) {
            Some(s) => s.1.push(point),
            None => out.push((name, vec![point])),
        }
    }
    for s in &mut out {
        s.1.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo.is_finite() && hi > 0.0 {
        (lo / 1.5, hi * 1.5)
    } else {
        (1.0, 10.0)
    }
}

fn panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    title: &str,
    y_desc: &str,
    data: &Series,
    x: (f64, f64),
) -> Drawn {
    let y = range(data.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d((x.0..x.1).log_scale(), (y.0..y.1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("particles")
        .y_desc(y_desc)
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.1e}"))
        .draw()?;
    for (i, (name, points)) in data.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                colour.stroke_width(2),
            ))?
            .label(name.as_str())
            .legend(move |(lx, ly)| PathElement::new(vec![(lx, ly), (lx + 16, ly)], colour));
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)
}

/// `bench.svg`: a panel each for steps/s and PIPS, and one for the speed-up over the
/// CPU where a case has one.
pub fn scaling_svg(scene: &str, cases: &[Case]) -> Result<String, String> {
    let x = range(cases.iter().map(|c| c.particles as f64));
    let rate = series(cases, |c| Some(c.run.rate.steps_per_s));
    let pips = series(cases, |c| Some(c.run.rate.pips));
    let speedup = series(cases, |c| {
        (c.backend != "cpu").then_some(c.speedup_vs_cpu).flatten()
    });
    let panels = if speedup.is_empty() { 2 } else { 3 };
    render((520 * panels as u32, 460), |root| {
        let areas = root.split_evenly((1, panels));
        panel(&areas[0], &format!("{scene}: steps/s"), "steps/s", &rate, x)?;
        panel(&areas[1], &format!("{scene}: PIPS"), "PIPS", &pips, x)?;
        if panels == 3 {
            panel(&areas[2], "speed-up over cpu", "x", &speedup, x)?;
        }
        Ok(())
    })
}
