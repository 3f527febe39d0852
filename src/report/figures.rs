//! The report's figures (SVG, with plotters): one chart type for lines and points against x,
//! one for a histogram with density curves over it.

use std::path::Path;

use plotters::prelude::*;

/// Colours of series 1, 2 … (cycled): `brash converge`'s.
pub use crate::plots::COLOURS;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A line through the points.
    Line,
    /// A line with a dot at every point.
    LinePoints,
    /// Dots only.
    Points,
    /// A dashed line.
    Dashed,
}

/// One series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Colour index into [`COLOURS`].
    pub colour: usize,
    /// How it is drawn.
    pub mark: Mark,
}

/// What a chart shows.
#[derive(Debug, Clone)]
pub struct Chart<'a> {
    /// Title above the chart.
    pub title: &'a str,
    /// X axis label, with its unit.
    pub x_label: &'a str,
    /// Y axis label, with its unit.
    pub y_label: &'a str,
    /// Logarithmic y axis (non-positive values left out).
    pub log_y: bool,
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

fn bounds(points: impl Iterator<Item = (f64, f64)>, log_y: bool) -> Option<(f64, f64, f64, f64)> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    let mut any = false;
    for (x, y) in points {
        if !(x.is_finite() && y.is_finite()) || (log_y && y <= 0.0) {
            continue;
        }
        any = true;
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !any {
        return None;
    }
    if x1 <= x0 {
        (x0, x1) = (x0 - 0.5, x1 + 0.5);
    }
    if log_y {
        (y0, y1) = (y0 / 2.0, y1 * 2.0);
    } else {
        let pad = if y1 > y0 {
            0.05 * (y1 - y0)
        } else {
            0.5 * y0.abs().max(1.0)
        };
        (y0, y1) = (y0 - pad, y1 + pad);
    }
    Some((x0, x1, y0, y1))
}

fn draw_series<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    s: &Series,
    log_y: bool,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let colour = COLOURS[s.colour % COLOURS.len()];
    let points: Vec<(f64, f64)> = s
        .points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_y || *y > 0.0))
        .collect();
    let style = ShapeStyle::from(&colour).stroke_width(2);
    let legend = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 20, y)], style);
    match s.mark {
        Mark::Line | Mark::LinePoints => {
            chart
                .draw_series(LineSeries::new(points.clone(), style))
                .map_err(err)?
                .label(s.label.clone())
                .legend(legend);
        }
        Mark::Dashed => {
            chart
                .draw_series(DashedLineSeries::new(points.clone(), 6, 4, style))
                .map_err(err)?
                .label(s.label.clone())
                .legend(legend);
        }
        Mark::Points => {
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                .map_err(err)?
                .label(s.label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        }
    }
    if s.mark == Mark::LinePoints {
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(err)?;
    }
    Ok(())
}

/// Every series of a chart, then its legend at `at`.
fn series_and_legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    series: &[Series],
    log_y: bool,
    at: SeriesLabelPosition,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for s in series {
        draw_series(chart, s, log_y)?;
    }
    chart
        .configure_series_labels()
        .position(at)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// Lines and points against x, with a legend, written as SVG to `path`.
pub fn xy_chart(path: &Path, chart: &Chart, series: &[Series]) -> Result<(), String> {
    let (x0, x1, y0, y1) = bounds(
        series.iter().flat_map(|s| s.points.iter().copied()),
        chart.log_y,
    )
    .ok_or_else(|| format!("{}: nothing to plot", chart.title))?;
    let root = SVGBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(chart.title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(90);
    if chart.log_y {
        let mut c = builder
            .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
            .map_err(err)?;
        c.configure_mesh()
            .x_desc(chart.x_label)
            .y_desc(chart.y_label)
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(err)?;
        series_and_legend(&mut c, series, true, SeriesLabelPosition::UpperLeft)?;
    } else {
        let mut c = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
        c.configure_mesh()
            .x_desc(chart.x_label)
            .y_desc(chart.y_label)
            .draw()
            .map_err(err)?;
        series_and_legend(&mut c, series, false, SeriesLabelPosition::UpperLeft)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// A probability-density histogram of `values` (`bins` equal bins from 0 to the largest) with
/// density curves over it, as SVG.
pub fn histogram_chart(
    path: &Path,
    chart: &Chart,
    values: &[f64],
    bins: usize,
    curves: &[Series],
) -> Result<(), String> {
    let hi = values.iter().copied().fold(0.0f64, f64::max);
    if values.is_empty() || hi <= 0.0 || bins == 0 {
        return Err(format!("{}: no values", chart.title));
    }
    let width = hi / bins as f64;
    let mut counts = vec![0usize; bins];
    for &v in values {
        counts[((v / width) as usize).min(bins - 1)] += 1;
    }
    let density: Vec<f64> = counts
        .iter()
        .map(|&c| c as f64 / (values.len() as f64 * width))
        .collect();
    let y1 = density
        .iter()
        .copied()
        .chain(curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)))
        .filter(|y| y.is_finite())
        .fold(0.0f64, f64::max)
        * 1.1;
    let root = SVGBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut c = ChartBuilder::on(&root)
        .caption(chart.title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..hi, 0.0..y1.max(f64::MIN_POSITIVE))
        .map_err(err)?;
    c.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .draw()
        .map_err(err)?;
    let grey = RGBColor(170, 170, 170);
    c.draw_series(density.iter().enumerate().map(|(k, &d)| {
        Rectangle::new(
            [(k as f64 * width, 0.0), ((k + 1) as f64 * width, d)],
            grey.mix(0.6).filled(),
        )
    }))
    .map_err(err)?
    .label(format!("amplitudes ({} peaks)", values.len()))
    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], grey.filled()));
    series_and_legend(&mut c, curves, false, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(err)?;
    Ok(())
}
