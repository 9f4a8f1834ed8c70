//! SVG charts of a report, rendered into memory (the caller writes them atomically).

use plotters::prelude::*;

use crate::report::Report;

const SIZE: (u32, u32) = (960, 420);

fn colour(category: &str) -> RGBColor {
    match category {
        "NL" => RGBColor(31, 119, 180),
        "PI" => RGBColor(214, 39, 40),
        "SU" => RGBColor(44, 160, 44),
        "transfer" => RGBColor(255, 127, 14),
        "comm" => RGBColor(23, 190, 207),
        "output" => RGBColor(148, 103, 189),
        _ => RGBColor(127, 127, 127),
    }
}

pub(crate) type Drawn = Result<(), Box<dyn std::error::Error>>;

pub(crate) fn render(
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<SVGBackend, plotters::coord::Shift>) -> Drawn,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(root.clone()).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// The series' legend, boxed, at `position`.
pub(crate) fn legend<'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, CT>,
    position: SeriesLabelPosition,
) -> Drawn {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(position)
        .draw()?;
    Ok(())
}

/// The NL/PI/SU breakdown as 100% stacked bars (the paper's Figures 9-10): one bar of
/// host time and, where GPU systems were timed, one of GPU time.
pub fn breakdown_svg(report: &Report) -> Result<String, String> {
    let mut bars: Vec<(&str, Vec<(&str, f64)>)> = vec![(
        "host",
        report
            .categories
            .iter()
            .map(|c| (c.name.as_str(), c.time.share_pct))
            .collect(),
    )];
    let gpu: Vec<(&str, f64)> = report
        .categories
        .iter()
        .filter_map(|c| c.time.gpu_share_pct.map(|p| (c.name.as_str(), p)))
        .collect();
    if !gpu.is_empty() {
        bars.push(("GPU", gpu));
    }
    let names: Vec<&str> = bars.iter().map(|b| b.0).collect();
    let title = format!(
        "{}: {} particles, {:.2} steps/s — time by category",
        report.scene.name, report.scene.particles, report.run.rate.steps_per_s
    );
    render(SIZE, |root| {
        let n = bars.len();
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(16)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..100f64, -0.5f64..(n as f64 - 0.5))?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .x_desc("share of time (%)")
            .y_labels(n)
            .y_label_formatter(&|y| {
                let i = y.round() as usize;
                names.get(i).map_or(String::new(), |s| (*s).to_owned())
            })
            .draw()?;
        let mut legend_done: Vec<&str> = Vec::new();
        for (i, (_, parts)) in bars.iter().enumerate() {
            let y = i as f64;
            let mut x = 0.0;
            for &(category, share) in parts {
                let c = colour(category);
                let rect = Rectangle::new([(x, y - 0.3), (x + share, y + 0.3)], c.filled());
                let drawn = chart.draw_series(std::iter::once(rect))?;
                if !legend_done.contains(&category) {
                    legend_done.push(category);
                    drawn.label(category).legend(move |(lx, ly)| {
                        Rectangle::new([(lx, ly - 5), (lx + 14, ly + 5)], c.filled())
                    });
                }
                if share >= 4.0 {
                    chart.draw_series(std::iter::once(Text::new(
                        format!("{share:.1}%"),
                        (x + 0.5, y),
                        ("sans-serif", 14).into_font().color(&WHITE),
                    )))?;
                }
                x += share;
            }
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

/// Mean time per step of every system, transfer and output row (host, and GPU where
/// timed), coloured by category.
pub fn systems_svg(report: &Report) -> Result<String, String> {
    let rows = &report.systems;
    let n = rows.len().max(1);
    let ms = |s: f64| s * 1e3;
    let top = rows
        .iter()
        .map(|r| ms(r.time.host.mean_s).max(r.time.gpu.as_ref().map_or(0.0, |g| ms(g.mean_s))))
        .fold(0.0, f64::max)
        .max(1e-6);
    let names: Vec<String> = rows
        .iter()
        .map(|r| format!("{} ({})", r.name, r.backend))
        .collect();
    let title = format!(
        "{}: mean time per step by system ({} threads)",
        report.scene.name, report.machine.threads
    );
    let height = (80 + 34 * n as u32).max(260);
    render((SIZE.0, height), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(16)
            .x_label_area_size(40)
            .y_label_area_size(150)
            .build_cartesian_2d(0f64..top * 1.15, -0.5f64..(n as f64 - 0.5))?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .x_desc("ms per step (paler bar: GPU time)")
            .y_labels(n)
            .y_label_formatter(&|y| {
                let i = y.round();
                if i < 0.0 || i >= n as f64 {
                    return String::new();
                }
                names.get(n - 1 - i as usize).cloned().unwrap_or_default()
            })
            .draw()?;
        // First row at the top, as the pipeline runs.
        for (i, r) in rows.iter().enumerate() {
            let y = (n - 1 - i) as f64;
            let c = colour(&r.category);
            let host = ms(r.time.host.mean_s);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(0.0, y - 0.35), (host, y + 0.05)],
                c.filled(),
            )))?;
            if let Some(g) = &r.time.gpu {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(0.0, y + 0.05), (ms(g.mean_s), y + 0.35)],
                    c.mix(0.45).filled(),
                )))?;
            }
            chart.draw_series(std::iter::once(Text::new(
                format!("{host:.3} ms, {:.1}%", r.time.share_pct),
                (host + top * 0.01, y - 0.1),
                ("sans-serif", 13),
            )))?;
        }
        Ok(())
    })
}
