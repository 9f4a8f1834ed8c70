//! Error-against-cost figures: a grid of log-log panels, each with its legend beside it.
//!
//! Errors and costs both span decades (wall time from seconds to hours, |A_F - 1| from
//! 0.01 to 10), so both axes are logarithmic. Only decades carry labels, and the axes
//! run from decade to decade, so every panel has at least two labelled ticks and no
//! label can run into the next; the 2..9 multiples are light grid lines. The legend sits
//! in a column of its own to the right of its chart, never over the points.

use std::ops::Range;
use std::path::Path;

use plotters::coord::combinators::BindKeyPoints;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::plot::{PlotError, render, series_color};

const PANEL: (u32, u32) = (820, 460);
const TITLE_H: u32 = 44;
/// The share of a panel's width its chart takes; the rest is the legend's.
const CHART_SHARE: f64 = 0.66;

/// One run series: points joined in the order given.
pub struct Line {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Index into the palette: lines that share one (a gauge in two schemes) are told
    /// apart by `dashed`.
    pub color: usize,
    pub dashed: bool,
}

/// A reference drawn in black dashes: a level across the whole panel (a published
/// error whose cost is not comparable), or points joined (one at a published cost).
pub enum Mark {
    Level(String, f64),
    Points(String, Vec<(f64, f64)>),
}

impl Mark {
    fn name(&self) -> &str {
        match self {
            Mark::Level(name, _) | Mark::Points(name, _) => name,
        }
    }
}

pub struct Panel {
    pub title: String,
    /// A log y axis (errors that span decades); else linear, for values near one
    /// such as A_F, where over and under matter as much as how far.
    pub log_y: bool,
    pub x_label: String,
    pub y_label: String,
    pub lines: Vec<Line>,
    pub marks: Vec<Mark>,
}

/// Draws `panels` in a grid `columns` wide under one title. Points that a log axis
/// cannot show (x or y <= 0, or not finite) are left out; a panel with none at all
/// is an error naming the file, as with the other charts.
pub fn plot_panels(
    path: impl AsRef<Path>,
    title: &str,
    columns: usize,
    panels: &[Panel],
) -> Result<(), PlotError> {
    let path = path.as_ref();
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns);
    let mut extents = Vec::with_capacity(panels.len());
    for panel in panels {
        let Some(extent) = extent(panel) else {
            return Err(PlotError::NoData {
                path: path.to_path_buf(),
            });
        };
        extents.push(extent);
    }
    let size = (PANEL.0 * columns as u32, PANEL.1 * rows as u32 + TITLE_H);
    render(path, size, |root| {
        let (head, body) = root.split_vertically(TITLE_H);
        head.titled(title, ("sans-serif", 26))
            .map_err(|e| e.to_string())?;
        let areas = body.split_evenly((rows, columns));
        for ((panel, (x, y)), area) in panels.iter().zip(extents).zip(areas) {
            draw_panel(&area, panel, x, y)?;
        }
        Ok(())
    })
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
    x: Range<f64>,
    y: Range<f64>,
) -> Result<(), String> {
    let log = |r: &Range<f64>| {
        (r.start..r.end)
            .log_scale()
            .with_key_points(decades(r))
            .with_light_points(multiples(r))
    };
    if panel.log_y {
        draw_chart(area, panel, log(&x), log(&y), &|v| decade_label(*v), x)
    } else {
        // plotters' own linear key points are round already; the range is widened to
        // round ticks so that the frame sits on one at each end.
        let (y, digits) = linear_ticks(y);
        let label = move |v: &f64| format!("{v:.digits$}");
        draw_chart(area, panel, log(&x), y.start..y.end, &label, x)
    }
}

fn draw_chart<DB, X, Y>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
    x_axis: X,
    y_axis: Y,
    y_label: &dyn Fn(&f64) -> String,
    x: Range<f64>,
) -> Result<(), String>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let width = area.dim_in_pixel().0;
    let (plot, legend) = area.split_horizontally((width as f64 * CHART_SHARE) as u32);
    let mut chart = ChartBuilder::on(&plot)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x_axis, y_axis)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .x_label_formatter(&|v| decade_label(*v))
        .y_label_formatter(y_label)
        .light_line_style(BLACK.mix(0.06))
        .bold_line_style(BLACK.mix(0.25))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut entries: Vec<(String, ShapeStyle, bool)> = Vec::new();
    for line in &panel.lines {
        let style = series_color(line.color).stroke_width(2);
        let points = visible(&line.points, panel.log_y);
        if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(points.clone(), 8, 5, style))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 4, style)))
                .map_err(|e| e.to_string())?;
        } else {
            chart
                .draw_series(LineSeries::new(points.clone(), style))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 4, style.filled())))
                .map_err(|e| e.to_string())?;
        }
        entries.push((line.name.clone(), style, line.dashed));
    }
    for (i, mark) in panel.marks.iter().enumerate() {
        // Greys that darken down the list: the paper's coarse row lightest.
        let grey = RGBColor(150 - 50 * (i as u8 % 3), 150 - 50 * (i as u8 % 3), 150);
        let style = grey.stroke_width(2);
        let points = match mark {
            Mark::Level(_, v) => visible(&[(x.start, *v), (x.end, *v)], panel.log_y),
            Mark::Points(_, p) => visible(p, panel.log_y),
        };
        chart
            .draw_series(DashedLineSeries::new(points.clone(), 8, 5, style))
            .map_err(|e| e.to_string())?;
        if let Mark::Points(..) = mark {
            chart
                .draw_series(points.iter().map(|&p| Cross::new(p, 5, style)))
                .map_err(|e| e.to_string())?;
        }
        entries.push((mark.name().to_owned(), style, true));
    }
    for (i, (name, style, dashed)) in entries.iter().enumerate() {
        let y = 40 + 20 * i as i32;
        let sample = if *dashed {
            vec![(6, y), (14, y), (20, y), (28, y)]
        } else {
            vec![(6, y), (28, y)]
        };
        if *dashed {
            for pair in sample.chunks(2) {
                legend
                    .draw(&PathElement::new(pair.to_vec(), *style))
                    .map_err(|e| e.to_string())?;
            }
        } else {
            legend
                .draw(&PathElement::new(sample, *style))
                .map_err(|e| e.to_string())?;
        }
        legend
            .draw(&Text::new(
                name.clone(),
                (34, y - 7),
                ("sans-serif", 14).into_font(),
            ))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The points the axes can show: finite, x > 0 (log), and y > 0 on a log y axis.
fn visible(points: &[(f64, f64)], log_y: bool) -> Vec<(f64, f64)> {
    points
        .iter()
        .copied()
        .filter(|&(x, y)| x.is_finite() && y.is_finite() && x > 0.0 && (y > 0.0 || !log_y))
        .collect()
}

/// The decade-to-decade extents of a panel's points, `None` when it has none.
fn extent(panel: &Panel) -> Option<(Range<f64>, Range<f64>)> {
    let log_y = panel.log_y;
    let mut points: Vec<(f64, f64)> = panel
        .lines
        .iter()
        .flat_map(|l| visible(&l.points, log_y))
        .collect();
    let x_only: Vec<f64> = points.iter().map(|p| p.0).collect();
    for mark in &panel.marks {
        match mark {
            Mark::Points(_, p) => points.extend(visible(p, log_y)),
            // A level has no x of its own: it spans whatever the runs span.
            Mark::Level(_, v) if v.is_finite() && (*v > 0.0 || !log_y) => {
                points.extend(x_only.iter().map(|&x| (x, *v)));
            }
            Mark::Level(..) => {}
        }
    }
    let (mut x, mut y) = (f64::INFINITY..0.0, f64::INFINITY..f64::NEG_INFINITY);
    for (px, py) in points {
        x = x.start.min(px)..x.end.max(px);
        y = y.start.min(py)..y.end.max(py);
    }
    let y = if log_y {
        to_decades(y.clone())
    } else {
        y.clone()
    };
    (x.start.is_finite() && y.start.is_finite()).then(|| (to_decades(x), y))
}

/// Widens a positive range out to whole decades, at least one decade wide.
pub fn to_decades(r: Range<f64>) -> Range<f64> {
    let lo = r.start.log10().floor();
    let mut hi = r.end.log10().ceil();
    if hi <= lo {
        hi = lo + 1.0;
    }
    10f64.powf(lo)..10f64.powf(hi)
}

/// The powers of ten from `r.start` to `r.end` (a range from `to_decades`).
pub fn decades(r: &Range<f64>) -> Vec<f64> {
    let (lo, hi) = (r.start.log10().round() as i32, r.end.log10().round() as i32);
    (lo..=hi).map(|e| 10f64.powi(e)).collect()
}

/// 2..9 times each decade inside `r`: the light grid lines.
fn multiples(r: &Range<f64>) -> Vec<f64> {
    let d = decades(r);
    d.iter()
        .take(d.len().saturating_sub(1))
        .flat_map(|&base| (2..10).map(move |k| k as f64 * base))
        .collect()
}

/// A linear axis widened out to round ticks, 1, 2 or 5 times a power of ten apart
/// (at most eight of them), with the decimals their labels need.
fn linear_ticks(r: Range<f64>) -> (Range<f64>, usize) {
    let span = if r.end > r.start {
        r.end - r.start
    } else {
        r.start.abs().max(1.0)
    };
    let base = 10f64.powf((span / 8.0).log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|k| k * base)
        .find(|step| span / step <= 8.0)
        .unwrap_or(10.0 * base);
    let lo = (r.start / step).floor() * step;
    let hi = ((r.end / step).ceil() * step).max(lo + step);
    let digits = (-step.log10().floor()).max(0.0) as usize;
    (lo..hi, digits)
}

/// "0.01", "1", "1000"; beyond that "1e4": short enough for any tick spacing.
pub fn decade_label(v: f64) -> String {
    let e = v.log10().round() as i32;
    match e {
        -2..=3 => format!("{:.*}", (-e).max(0) as usize, 10f64.powi(e)),
        _ => format!("1e{e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_snap_out_to_decades() {
        let r = to_decades(0.013..3700.0);
        assert_eq!(
            decades(&r),
            vec![0.01, 0.1, 1.0, 10.0, 100.0, 1000.0, 10000.0]
        );
        // One decade at least, even for a single value.
        assert_eq!(decades(&to_decades(5.0..5.0)), vec![1.0, 10.0]);
        assert_eq!(decades(&to_decades(10.0..10.0)), vec![10.0, 100.0]);
        let light = multiples(&to_decades(2.0..30.0));
        assert_eq!(light.len(), 16);
        assert!(light.contains(&20.0) && !light.contains(&10.0));
    }

    #[test]
    fn linear_ticks_are_round() {
        // 0.84 wide: 0.1 apart would be 9 ticks, so 0.2 apart.
        let (r, digits) = linear_ticks(0.93..1.77);
        assert_eq!(digits, 1);
        assert!(
            (r.start - 0.8).abs() < 1e-12 && (r.end - 1.8).abs() < 1e-12,
            "{r:?}"
        );
        // A single value gets a span of its own: 2 wide, ticks 0.5 apart.
        let (r, digits) = linear_ticks(2.0..2.0);
        assert_eq!(digits, 1);
        assert!(r.start <= 2.0 && r.end > 2.0);
    }

    #[test]
    fn decade_labels_are_short() {
        let labels: Vec<String> = [0.01, 0.1, 1.0, 10.0, 1000.0, 1e4, 1e6, 1e-3]
            .into_iter()
            .map(decade_label)
            .collect();
        assert_eq!(
            labels,
            ["0.01", "0.1", "1", "10", "1000", "1e4", "1e6", "1e-3"]
        );
    }

    #[test]
    fn panels_label_only_decades_and_list_every_series() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.svg");
        let line = |name: &str, pts: &[(f64, f64)]| Line {
            name: name.into(),
            points: pts.to_vec(),
            color: name.len(),
            dashed: name.starts_with('m'),
        };
        let panels = [
            Panel {
                title: "heights".into(),
                log_y: true,
                x_label: "wall time (s)".into(),
                y_label: "|A_F - 1|".into(),
                lines: vec![
                    line("2011 cpu", &[(60.0, 0.4), (700.0, 0.2), (7200.0, 0.08)]),
                    line("modern cpu", &[(120.0, 0.3), (0.0, 9.0)]),
                ],
                marks: vec![Mark::Level("paper 100k".into(), 0.243)],
            },
            Panel {
                title: "pressures".into(),
                log_y: false,
                x_label: "particles".into(),
                y_label: "P_F".into(),
                lines: vec![line("2011 cpu", &[(1e4, 3.0), (1e5, 2.8)])],
                marks: vec![Mark::Points("paper".into(), vec![(1e6, 0.51)])],
            },
        ];
        plot_panels(&path, "error against cost", 2, &panels).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        for name in [
            "2011 cpu",
            "modern cpu",
            "paper 100k",
            "heights",
            "pressures",
        ] {
            assert!(svg.contains(name), "{name} missing");
        }
        // Labels only at decades: 1000 s is a tick, 2000 s is not.
        let texts: Vec<&str> = svg
            .split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim()))
            .collect();
        assert!(
            texts.contains(&"1000") && texts.contains(&"1e4"),
            "{texts:?}"
        );
        assert!(
            !texts.contains(&"2000") && !texts.contains(&"7000"),
            "{texts:?}"
        );
    }

    #[test]
    fn a_panel_with_nothing_to_show_names_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.svg");
        let panel = Panel {
            title: "t".into(),
            log_y: true,
            x_label: "x".into(),
            y_label: "y".into(),
            lines: vec![Line {
                name: "zero".into(),
                points: vec![(0.0, 1.0), (f64::NAN, 2.0)],
                color: 0,
                dashed: false,
            }],
            marks: vec![],
        };
        let err = plot_panels(&path, "t", 1, &[panel]).unwrap_err();
        assert!(err.to_string().contains("empty.svg"));
        assert!(!path.exists());
    }
}
