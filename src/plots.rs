//! Plots the project draws itself (SVG, with plotters): what users would rather look at than
//! read.

use std::path::Path;

use plotters::prelude::*;

use crate::converge::Study;

/// Colours of hot spots HS1, HS2 … (cycled); the report's series use them too.
pub const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Life damage against the load interval, one line per hot spot (and variant), log–log, with
/// Richardson's estimate as a dashed level where the order was clean.
pub fn damage_against_interval(study: &Study, path: &Path) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let points: Vec<(f64, f64)> = study
        .convergence
        .iter()
        .flat_map(|c| {
            c.intervals_s
                .iter()
                .copied()
                .zip(c.life_damage.iter().copied())
        })
        .filter(|(_, d)| *d > 0.0)
        .collect();
    if points.is_empty() {
        return Err("no positive damage to plot".into());
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in &points {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Life damage against the load interval (= FEM step): {}",
                study.launch.display()
            ),
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            (x0 * 1e3 / 1.5..x1 * 1e3 * 1.5).log_scale(),
            (y0 / 2.0..y1 * 2.0).log_scale(),
        )
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("load interval = FEM step, ms")
        .y_desc("life damage in the sub-condition (Eq. 22), -")
        .draw()
        .map_err(|x| e(&x))?;
    let variants: Vec<&String> = {
        let mut v: Vec<&String> = study.convergence.iter().map(|c| &c.variant).collect();
        v.dedup();
        v
    };
    for c in &study.convergence {
        let colour = COLOURS[(c.hot_spot_id as usize - 1) % COLOURS.len()];
        let dashed = variants.iter().position(|v| **v == c.variant).unwrap_or(0) % 2 == 1;
        let line: Vec<(f64, f64)> = c
            .intervals_s
            .iter()
            .zip(&c.life_damage)
            .filter(|(_, d)| **d > 0.0)
            .map(|(h, d)| (h * 1e3, *d))
            .collect();
        let label = if c.variant.is_empty() {
            format!("HS{}", c.hot_spot_id)
        } else {
            format!("HS{} [{}]", c.hot_spot_id, c.variant)
        };
        let style = ShapeStyle::from(&colour).stroke_width(if dashed { 1 } else { 2 });
        chart
            .draw_series(LineSeries::new(line.clone(), style))
            .map_err(|x| e(&x))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        chart
            .draw_series(line.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(|x| e(&x))?;
        if let Some((_, d_inf)) = c.richardson
            && d_inf > 0.0
        {
            let span = [(x0 * 1e3 / 1.5, d_inf), (x1 * 1e3 * 1.5, d_inf)];
            chart
                .draw_series(DashedLineSeries::new(span, 4, 4, colour.mix(0.6).into()))
                .map_err(|x| e(&x))?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// One method's point on a speed-against-error plot.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedError {
    /// The method and its settings, as the legend shows them.
    pub label: String,
    /// Wall time, s.
    pub wall_s: f64,
    /// Per hot spot: |damage − reference damage| / reference, and |peak − reference peak| /
    /// reference peak (fractions).
    pub damage_error: Vec<f64>,
    /// See `damage_error`.
    pub peak_error: Vec<f64>,
}

/// What a speed-against-error plot's axes and reference line say.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedErrorLabels<'a> {
    /// The x axis: what wall time is measured.
    pub wall: &'a str,
    /// The y axis: what the error is measured against.
    pub error: &'a str,
    /// The reference, as the legend names its line.
    pub reference: &'a str,
}

impl SpeedErrorLabels<'static> {
    /// The FEM methods' plot: the FEM stage's wall time, errors against direct Newmark.
    pub const FEM: SpeedErrorLabels<'static> = SpeedErrorLabels {
        wall: "wall time of the FEM stage over the window, s (one core)",
        error: "|error| against direct Newmark, fraction (filled: damage, open: peak stress)",
        reference: "reference (direct Newmark)",
    };
}

/// Wall time against the error in damage (filled) and peak stress (open) at each hot spot,
/// log–log, one colour per method; errors below `floor` are drawn at it; the reference's wall
/// time as a dashed vertical line.
pub fn speed_against_error(
    points: &[SpeedError],
    reference_wall_s: f64,
    title: &str,
    labels: SpeedErrorLabels,
    path: &Path,
) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let floor = 1e-6;
    let all_errors = points
        .iter()
        .flat_map(|p| p.damage_error.iter().chain(&p.peak_error))
        .map(|v| v.max(floor));
    let (smallest, largest) =
        all_errors.fold((f64::MAX, floor * 10.0), |(a, b), v| (a.min(v), b.max(v)));
    let (y0, y1) = (smallest.min(largest / 10.0) / 3.0, largest * 3.0);
    let walls = points.iter().map(|p| p.wall_s).chain([reference_wall_s]);
    let (x0, x1) = walls.fold((f64::MAX, f64::MIN), |(a, b), w| (a.min(w), b.max(w)));
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d((x0 / 2.0..x1 * 2.0).log_scale(), (y0..y1).log_scale())
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc(labels.wall)
        .y_desc(labels.error)
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .draw()
        .map_err(|x| e(&x))?;
    chart
        .draw_series(DashedLineSeries::new(
            [(reference_wall_s, y0), (reference_wall_s, y1)],
            6,
            4,
            BLACK.mix(0.6).into(),
        ))
        .map_err(|x| e(&x))?
        .label(format!("{}, {reference_wall_s:.0} s", labels.reference))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.6)));
    for (k, p) in points.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let damage: Vec<(f64, f64)> = p
            .damage_error
            .iter()
            .map(|v| (p.wall_s, v.max(floor)))
            .collect();
        let peak: Vec<(f64, f64)> = p
            .peak_error
            .iter()
            .map(|v| (p.wall_s, v.max(floor)))
            .collect();
        chart
            .draw_series(damage.iter().map(|&q| Circle::new(q, 5, colour.filled())))
            .map_err(|x| e(&x))?
            .label(p.label.clone())
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
        chart
            .draw_series(
                peak.iter()
                    .map(|&q| Circle::new(q, 7, colour.stroke_width(2))),
            )
            .map_err(|x| e(&x))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
