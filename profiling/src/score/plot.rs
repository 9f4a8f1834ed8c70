//! SVG charts of a validation: gauge histories of runs beside the experiment (as the
//! paper's Figures 7-8) and error against cost (wall time or particle count).
//!
//! Charts are rendered into memory and then written through a temporary file that is
//! renamed over the target, so an interrupted run leaves either the old chart or the
//! new one, never half an SVG that a report would embed.

use std::ffi::OsString;
use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

const SIZE: (u32, u32) = (1024, 640);

/// A history cut into runs of finite `(t, y)` points.
type Segments = Vec<Vec<(f64, f64)>>;

/// Why a chart could not be written; always names the file it was meant for.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{}: nothing to plot (no finite points)", path.display())]
    NoData { path: PathBuf },
    #[error("cannot render {}: {message}", path.display())]
    Render { path: PathBuf, message: String },
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Draws several named `(t, y)` histories on one chart with a legend. The first series
/// is drawn in black, the others in palette colours: put the experiment first and it
/// stands out from the runs compared with it. Points where t or y is NaN (or
/// infinite) are left out and the line is broken there rather than bridged, so a gap
/// in a gauge record shows as a gap.
///
/// # Panics
/// If a series' `t` and `y` differ in length.
pub fn plot_series(
    path: impl AsRef<Path>,
    title: &str,
    y_label: &str,
    series: &[(&str, &[f64], &[f64])],
) -> Result<(), PlotError> {
    let path = path.as_ref();
    let segmented: Vec<(&str, Segments)> = series
        .iter()
        .map(|&(name, t, y)| {
            assert_eq!(
                t.len(),
                y.len(),
                "plot_series: {name}: t and y lengths differ"
            );
            (name, finite_segments(t, y))
        })
        .collect();
    let points = segmented
        .iter()
        .flat_map(|(_, segments)| segments.iter().flatten().copied());
    let Some((x_range, y_range)) = bounds(points) else {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
        });
    };
    render(path, SIZE, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(pad(x_range, 0.0), pad(y_range, 0.05))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(y_label)
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, (name, segments)) in segmented.iter().enumerate() {
            let color = if i == 0 { BLACK } else { series_color(i - 1) };
            chart
                .draw_series(
                    segments
                        .iter()
                        .map(|segment| PathElement::new(segment.clone(), color.stroke_width(2))),
                )
                .map_err(|e| e.to_string())?
                .label(*name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        draw_legend(&mut chart)
    })
}

/// Draws one line with markers per named series of `(x, y)` points, e.g. P_F of each
/// gauge against wall time or particle count. With `log_x` the x axis is logarithmic,
/// since resolution studies step the particle count by factors of ten; points with
/// x <= 0 cannot sit on such an axis and are left out, as are NaN or infinite values.
/// Points are drawn in the order given.
pub fn plot_scatter(
    path: impl AsRef<Path>,
    title: &str,
    x_label: &str,
    y_label: &str,
    log_x: bool,
    series: &[(&str, &[(f64, f64)])],
) -> Result<(), PlotError> {
    let path = path.as_ref();
    let kept: Vec<(&str, Vec<(f64, f64)>)> = series
        .iter()
        .map(|&(name, points)| {
            let points = points
                .iter()
                .copied()
                .filter(|&(x, y)| x.is_finite() && y.is_finite() && (!log_x || x > 0.0))
                .collect();
            (name, points)
        })
        .collect();
    let Some((x_range, y_range)) = bounds(kept.iter().flat_map(|(_, p)| p.iter().copied())) else {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
        });
    };
    let y_range = pad(y_range, 0.05);
    let labels = Labels {
        title,
        x: x_label,
        y: y_label,
    };
    render(path, SIZE, |root| {
        if log_x {
            let x_range = if x_range.start == x_range.end {
                x_range.start / 2.0..x_range.end * 2.0
            } else {
                x_range.start / 1.1..x_range.end * 1.1
            };
            draw_scatter(root, &labels, x_range.log_scale(), y_range, &kept)
        } else {
            draw_scatter(root, &labels, pad(x_range, 0.05), y_range, &kept)
        }
    })
}

struct Labels<'a> {
    title: &'a str,
    x: &'a str,
    y: &'a str,
}

/// Generic over the x coordinate so that the linear and the logarithmic axis share
/// one drawing routine.
fn draw_scatter<X>(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    labels: &Labels<'_>,
    x_spec: X,
    y_range: Range<f64>,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), String>
where
    X: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(root)
        .caption(labels.title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x_spec, y_range)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(labels.x)
        .y_desc(labels.y)
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, (name, points)) in series.iter().enumerate() {
        let color = series_color(i);
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
            .map_err(|e| e.to_string())?;
    }
    draw_legend(&mut chart)
}

fn draw_legend<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

/// Tableau's ten colours first (distinct on screen and in print), then Palette99's.
pub(super) fn series_color(i: usize) -> RGBColor {
    const TEN: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    match TEN.get(i) {
        Some(&(r, g, b)) => RGBColor(r, g, b),
        None => {
            let c = Palette99::pick(i - TEN.len()).to_rgba();
            RGBColor(c.0, c.1, c.2)
        }
    }
}

/// Renders into a String, then writes `<path>.tmp` and renames it over `path`: the
/// rename is atomic within one folder, so readers never see a partial file.
pub(super) fn render(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let render_error = |message: String| PlotError::Render {
        path: path.to_path_buf(),
        message,
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| render_error(e.to_string()))?;
        draw(&root).map_err(render_error)?;
        root.present().map_err(|e| render_error(e.to_string()))?;
    }
    let mut tmp = OsString::from(path.as_os_str());
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let io_error = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    std::fs::write(&tmp, svg).map_err(io_error)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io_error(e)
    })
}

/// Splits a history into runs of finite points, breaking it wherever t or y is not.
fn finite_segments(t: &[f64], y: &[f64]) -> Segments {
    let mut segments = Vec::new();
    let mut current = Vec::new();
    for (&ti, &yi) in t.iter().zip(y) {
        if ti.is_finite() && yi.is_finite() {
            current.push((ti, yi));
        } else if !current.is_empty() {
            segments.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        segments.push(current);
    }
    segments
}

/// The x and y extents of the points, `None` when there are none.
fn bounds(points: impl Iterator<Item = (f64, f64)>) -> Option<(Range<f64>, Range<f64>)> {
    points.fold(None, |acc, (x, y)| {
        Some(match acc {
            None => (x..x, y..y),
            Some((xr, yr)) => (
                xr.start.min(x)..xr.end.max(x),
                yr.start.min(y)..yr.end.max(y),
            ),
        })
    })
}

/// Widens a range by `fraction` of its span on each side so that extremes do not sit
/// on the frame; a single value gets a span of its own, since plotters cannot map an
/// empty range.
fn pad(range: Range<f64>, fraction: f64) -> Range<f64> {
    let span = range.end - range.start;
    if span > 0.0 {
        range.start - fraction * span..range.end + fraction * span
    } else {
        let half = if range.start == 0.0 {
            1.0
        } else {
            0.5 * range.start.abs()
        };
        range.start - half..range.end + half
    }
}

#[cfg(test)]
mod tests {
    use crate::score::{PlotError, plot_scatter, plot_series};
    use std::path::Path;

    fn read_svg(path: &Path) -> String {
        let text = std::fs::read_to_string(path).unwrap();
        assert!(text.starts_with("<svg"), "{}", &text[..text.len().min(80)]);
        assert!(text.trim_end().ends_with("</svg>"));
        text
    }

    #[test]
    fn series_chart_has_every_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("h2.svg");
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
        let exp: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let mut run: Vec<f64> = t.iter().map(|t| 0.9 * t.sin()).collect();
        run[50] = f64::NAN;
        plot_series(
            &path,
            "H2",
            "h (m)",
            &[("experiment", &t, &exp), ("run dp=0.01", &t, &run)],
        )
        .unwrap();
        let text = read_svg(&path);
        assert!(text.contains("experiment") && text.contains("run dp=0.01"));
        assert!(!text.contains("NaN"));
        assert!(!dir.path().join("h2.svg.tmp").exists());
    }

    #[test]
    fn scatter_chart_linear_and_log() {
        let dir = tempfile::tempdir().unwrap();
        let h1 = [(1e4, 1.49), (1e5, 1.04), (1e6, 0.80), (0.0, 9.0)];
        let h2 = [(1e4, 1.51), (1e5, f64::NAN), (1e6, 0.81)];
        for log_x in [false, true] {
            let path = dir.path().join(format!("pf_{log_x}.svg"));
            plot_scatter(
                &path,
                "P_F against particles",
                "particles",
                "P_F",
                log_x,
                &[("H1", &h1), ("H2", &h2)],
            )
            .unwrap();
            let text = read_svg(&path);
            assert!(text.contains("H1") && text.contains("H2"));
        }
    }

    #[test]
    fn single_point_still_plots() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("one.svg");
        plot_scatter(&path, "one", "x", "y", true, &[("only", &[(5.0, 2.0)])]).unwrap();
        assert!(read_svg(&path).contains("only"));
    }

    #[test]
    fn errors_name_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.svg");
        let nan = [f64::NAN; 3];
        let err = plot_series(&path, "t", "y", &[("x", &nan, &nan)]).unwrap_err();
        assert!(matches!(err, PlotError::NoData { .. }));
        assert!(err.to_string().contains("empty.svg"));
        assert!(!path.exists());

        let missing = dir.path().join("no/such/folder/p.svg");
        let t = [0.0, 1.0];
        let err = plot_series(&missing, "t", "y", &[("x", &t, &t)]).unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }));
        assert!(err.to_string().contains("no/such/folder/p.svg"));
    }
}
