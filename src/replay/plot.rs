//! Figures as plain data, and their drawing into PNG files with plotters. A statistic describes
//! its figure (panels of line series, or density maps) and this module draws it the way the
//! paper's panels look: labelled axes, a legend when there is more than one series, log axes for
//! the MSD, and a colour bar beside every map; planes drawn to scale are `scene`'s. Text uses the DejaVu Sans font embedded from
//! `assets/fonts/` (Bitstream Vera licence, `assets/fonts/DejaVuSans-LICENSE.txt`), so drawing
//! needs no system font or library and gives the same bytes on every machine.

use super::ReplayError;
use super::scene::{ScenePanel, draw_scenes};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

pub(super) const FONT: &str = "sans-serif";
const FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A solid line through the points.
    Line,
    /// A dashed line (reference curves).
    Dashed,
    /// Markers only.
    Markers,
    /// A solid line with a marker at each point.
    LineMarkers,
}

/// One named curve of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points; non-finite points are left out of the drawing.
    pub points: Vec<[f64; 2]>,
    /// How it is drawn.
    pub style: SeriesStyle,
}

/// A panel of line series on linear or logarithmic axes.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePanel {
    /// Caption: the quantity and the figure or equation of the paper it reproduces.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// Logarithmic horizontal axis.
    pub x_log: bool,
    /// Logarithmic vertical axis.
    pub y_log: bool,
    /// Curves, drawn in order.
    pub series: Vec<Series>,
    /// When runs are compared, join series of the same label from every run into one curve
    /// (Fig. 10 plots one point per run against the concentration) instead of one curve per run.
    pub join_runs: bool,
}

/// A 2-D map of values on a regular grid, with a colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPanel {
    /// Caption.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// Colour bar label.
    pub value_label: String,
    /// Lower-left corner of the grid.
    pub origin: [f64; 2],
    /// Cell size.
    pub cell: f64,
    /// Cells along x and y.
    pub size: [usize; 2],
    /// Values, x fastest; `NaN` cells are drawn grey (e.g. inside the body).
    pub values: Vec<f64>,
    /// A closed outline drawn over the map (the body's cross section).
    pub outline: Vec<[f64; 2]>,
}

/// A whole figure: one PNG.
#[derive(Debug, Clone, PartialEq)]
pub enum Figure {
    /// Line panels stacked top to bottom.
    Lines(Vec<LinePanel>),
    /// Maps side by side, sharing one colour scale.
    Maps(Vec<MapPanel>),
    /// Planes drawn to scale side by side, each with its own colour bar or legend.
    Scenes(Vec<ScenePanel>),
}

impl Figure {
    /// Several runs' figures of one statistic made into one: line series overlaid with the run's
    /// name in the legend, maps side by side with the run's name in the caption.
    pub fn overlay(cases: &[(String, Figure)]) -> Figure {
        let Some((_, first)) = cases.first() else {
            return Figure::Lines(Vec::new());
        };
        match first {
            Figure::Lines(panels) => {
                let mut merged = panels.clone();
                for (index, panel) in merged.iter_mut().enumerate() {
                    panel.series.clear();
                    let case_panels: Vec<&LinePanel> = cases
                        .iter()
                        .filter_map(|(_, figure)| match figure {
                            Figure::Lines(panels) => panels.get(index),
                            _ => None,
                        })
                        .collect();
                    // A curve every run has alike (an analytic reference, such as the Gaussian
                    // of pdf_u) is drawn once, under its own label.
                    let shared: Vec<Series> = match case_panels.as_slice() {
                        [first, _, ..] if !panel.join_runs => first
                            .series
                            .iter()
                            .filter(|series| case_panels.iter().all(|other| other.series.contains(series)))
                            .cloned()
                            .collect(),
                        _ => Vec::new(),
                    };
                    for (case, figure) in cases {
                        let Figure::Lines(case_panels) = figure else {
                            continue;
                        };
                        let Some(case_panel) = case_panels.get(index) else {
                            continue;
                        };
                        for series in &case_panel.series {
                            if panel.join_runs {
                                match panel.series.iter_mut().find(|s| s.label == series.label) {
                                    Some(joined) => joined.points.extend_from_slice(&series.points),
                                    None => panel.series.push(series.clone()),
                                }
                            } else if !shared.contains(series) {
                                let label = if case_panel.series.len() - shared.len() == 1 {
                                    case.clone()
                                } else {
                                    format!("{case}: {}", series.label)
                                };
                                panel.series.push(Series { label, ..series.clone() });
                            }
                        }
                    }
                    panel.series.extend(shared);
                    if panel.join_runs {
                        for series in &mut panel.series {
                            series.points.sort_by(|a, b| a[0].total_cmp(&b[0]));
                        }
                    }
                }
                Figure::Lines(merged)
            }
            Figure::Maps(_) => {
                let mut maps = Vec::new();
                for (case, figure) in cases {
                    if let Figure::Maps(panels) = figure {
                        for panel in panels {
                            maps.push(MapPanel { title: format!("{case}: {}", panel.title), ..panel.clone() });
                        }
                    }
                }
                Figure::Maps(maps)
            }
            Figure::Scenes(_) => {
                let mut scenes = Vec::new();
                for (case, figure) in cases {
                    if let Figure::Scenes(panels) = figure {
                        for panel in panels {
                            scenes.push(ScenePanel { title: format!("{case}: {}", panel.title), ..panel.clone() });
                        }
                    }
                }
                Figure::Scenes(scenes)
            }
        }
    }

    /// Draw into a PNG file.
    pub fn draw(&self, path: &Path) -> Result<(), ReplayError> {
        register_font()?;
        let result = match self {
            Figure::Lines(panels) => draw_line_figure(path, panels),
            Figure::Maps(panels) => draw_map_figure(path, panels),
            Figure::Scenes(panels) => draw_scenes(path, panels),
        };
        result.map_err(|message| ReplayError::Plot { path: path.to_path_buf(), message })
    }
}

fn register_font() -> Result<(), ReplayError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let registered =
        *REGISTERED.get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if registered {
        Ok(())
    } else {
        Err(ReplayError::Plot {
            path: "assets/fonts/DejaVuSans.ttf".into(),
            message: "the embedded font could not be read".into(),
        })
    }
}

/// Colours of successive series (a colour-blind-safe qualitative palette).
pub(super) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

pub(super) fn text_error<E: std::fmt::Debug>(error: E) -> String {
    format!("{error:?}")
}

fn draw_line_figure(path: &Path, panels: &[LinePanel]) -> Result<(), String> {
    let rows = panels.len().max(1);
    let height = if rows == 1 { 600 } else { 420 * rows as u32 };
    let root = BitMapBackend::new(path, (820, height)).into_drawing_area();
    root.fill(&WHITE).map_err(text_error)?;
    let areas = root.split_evenly((rows, 1));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        draw_line_panel(area, panel)?;
    }
    root.present().map_err(text_error)
}

/// Data range of one axis, padded; on a log axis only positive values count.
fn axis_range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for value in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        low = low.min(value);
        high = high.max(value);
    }
    if !low.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        if high <= low {
            return (low / 2.0, low * 2.0);
        }
        let factor = (high / low).powf(0.05);
        (low / factor, high * factor)
    } else {
        if high <= low {
            let half = if low == 0.0 { 1.0 } else { 0.1 * low.abs() };
            return (low - half, high + half);
        }
        let pad = 0.05 * (high - low);
        (low - pad, high + pad)
    }
}

fn drawable(point: &[f64; 2], panel: &LinePanel) -> bool {
    point[0].is_finite() && point[1].is_finite() && (!panel.x_log || point[0] > 0.0) && (!panel.y_log || point[1] > 0.0)
}

fn draw_line_panel(area: &DrawingArea<BitMapBackend, Shift>, panel: &LinePanel) -> Result<(), String> {
    let points = || panel.series.iter().flat_map(|s| s.points.iter()).filter(|p| drawable(p, panel));
    let (x_low, x_high) = axis_range(points().map(|p| p[0]), panel.x_log);
    let (y_low, y_high) = axis_range(points().map(|p| p[1]), panel.y_log);
    match (panel.x_log, panel.y_log) {
        (false, false) => {
            draw_line_chart(area, panel, RangedCoordf64::from(x_low..x_high), RangedCoordf64::from(y_low..y_high))
        }
        (true, false) => draw_line_chart(
            area,
            panel,
            LogCoord::from((x_low..x_high).log_scale()),
            RangedCoordf64::from(y_low..y_high),
        ),
        (false, true) => draw_line_chart(
            area,
            panel,
            RangedCoordf64::from(x_low..x_high),
            LogCoord::from((y_low..y_high).log_scale()),
        ),
        (true, true) => draw_line_chart(
            area,
            panel,
            LogCoord::from((x_low..x_high).log_scale()),
            LogCoord::from((y_low..y_high).log_scale()),
        ),
    }
}

fn draw_line_chart<X, Y>(area: &DrawingArea<BitMapBackend, Shift>, panel: &LinePanel, x: X, y: Y) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(x, y)
        .map_err(text_error)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .axis_desc_style((FONT, 18))
        .label_style((FONT, 14))
        .light_line_style(RGBColor(235, 235, 235));
    // plotters labels a log axis's ticks with the full f64 (0.30000000000000004), which overlap.
    if panel.x_log {
        mesh.x_label_formatter(&|value| log_tick_label(*value));
    }
    if panel.y_log {
        mesh.y_label_formatter(&|value| log_tick_label(*value));
    }
    mesh.draw().map_err(text_error)?;
    for (index, series) in panel.series.iter().enumerate() {
        let colour = PALETTE[index % PALETTE.len()];
        let points: Vec<(f64, f64)> =
            series.points.iter().filter(|p| drawable(p, panel)).map(|p| (p[0], p[1])).collect();
        let line_style = colour.stroke_width(2);
        let annotation = match series.style {
            SeriesStyle::Line => chart.draw_series(LineSeries::new(points, line_style)).map_err(text_error)?,
            SeriesStyle::Dashed => {
                chart.draw_series(DashedLineSeries::new(points, 8, 5, line_style)).map_err(text_error)?
            }
            SeriesStyle::Markers => {
                chart.draw_series(points.into_iter().map(|p| Circle::new(p, 3, colour.filled()))).map_err(text_error)?
            }
            SeriesStyle::LineMarkers => {
                chart.draw_series(LineSeries::new(points.clone(), line_style)).map_err(text_error)?;
                chart.draw_series(points.into_iter().map(|p| Circle::new(p, 3, colour.filled()))).map_err(text_error)?
            }
        };
        annotation
            .label(series.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(2)));
    }
    if panel.series.len() > 1 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()
            .map_err(text_error)?;
    }
    Ok(())
}

/// A log axis's tick label: three significant digits (integers from 100 up), without trailing
/// zeros: 0.3, 0.0125, 20, 1e-5.
pub fn log_tick_label(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let magnitude = value.abs().log10().floor();
    if !(-4.0..6.0).contains(&magnitude) {
        let mantissa = format!("{:.2}", value / 10f64.powf(magnitude));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{magnitude}");
    }
    let decimals = (2.0 - magnitude).max(0.0) as usize;
    let text = format!("{value:.decimals$}");
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text }
}

/// A perceptually ordered colour scale from dark blue through green to yellow.
pub(super) fn colour_scale(fraction: f64) -> RGBColor {
    const ANCHORS: [(f64, f64, f64); 5] =
        [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];
    let position = fraction.clamp(0.0, 1.0) * (ANCHORS.len() - 1) as f64;
    let index = (position.floor() as usize).min(ANCHORS.len() - 2);
    let weight = position - index as f64;
    let (a, b) = (ANCHORS[index], ANCHORS[index + 1]);
    let mix = |p: f64, q: f64| (p + weight * (q - p)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn draw_map_figure(path: &Path, panels: &[MapPanel]) -> Result<(), String> {
    let columns = panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (680 * columns + 140, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(text_error)?;
    let (maps_area, bar_area) = root.split_horizontally(680 * columns);
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for value in panels.iter().flat_map(|p| p.values.iter()).filter(|v| v.is_finite()) {
        low = low.min(*value);
        high = high.max(*value);
    }
    if !low.is_finite() {
        (low, high) = (0.0, 1.0);
    } else if high <= low {
        high = low + 1.0;
    }
    let areas = maps_area.split_evenly((1, columns as usize));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        draw_map_panel(area, panel, low, high)?;
    }
    let label = panels.first().map(|p| p.value_label.as_str()).unwrap_or("");
    draw_colour_bar(&bar_area.margin(60, 62, 0, 30), label, low, high)?;
    root.present().map_err(text_error)
}

/// A vertical colour bar of `colour_scale` from `low` to `high`, labelled, filling `area`.
pub(super) fn draw_colour_bar(
    area: &DrawingArea<BitMapBackend, Shift>,
    label: &str,
    low: f64,
    high: f64,
) -> Result<(), String> {
    let mut bar =
        ChartBuilder::on(area).y_label_area_size(80).build_cartesian_2d(0.0..1.0, low..high).map_err(text_error)?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_desc(label)
        .axis_desc_style((FONT, 16))
        .label_style((FONT, 13))
        .draw()
        .map_err(text_error)?;
    let steps = 128;
    bar.draw_series((0..steps).map(|k| {
        let v0 = low + (high - low) * k as f64 / steps as f64;
        let v1 = low + (high - low) * (k + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, v0), (1.0, v1)], colour_scale((k as f64 + 0.5) / steps as f64).filled())
    }))
    .map_err(text_error)?;
    Ok(())
}

/// Cells of `size` from `origin` (first axis fastest), each filled with `colour(value)` or grey
/// where the value is not finite (solid).
pub(super) fn draw_cells<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    origin: [f64; 2],
    cell: f64,
    size: [usize; 2],
    values: &[f64],
    colour: impl Fn(f64) -> RGBColor,
) -> Result<(), String> {
    let [columns, rows] = size;
    let grey = RGBColor(190, 190, 190);
    chart
        .draw_series((0..rows).flat_map(|j| (0..columns).map(move |i| (i, j))).map(|(i, j)| {
            let value = values.get(i + columns * j).copied().unwrap_or(f64::NAN);
            let fill = if value.is_finite() { colour(value) } else { grey };
            let x0 = origin[0] + cell * i as f64;
            let y0 = origin[1] + cell * j as f64;
            Rectangle::new([(x0, y0), (x0 + cell, y0 + cell)], fill.filled())
        }))
        .map_err(text_error)?;
    Ok(())
}

fn draw_map_panel(
    area: &DrawingArea<BitMapBackend, Shift>,
    panel: &MapPanel,
    low: f64,
    high: f64,
) -> Result<(), String> {
    let [columns, rows] = panel.size;
    let x_range = panel.origin[0]..panel.origin[0] + panel.cell * columns as f64;
    let y_range = panel.origin[1]..panel.origin[1] + panel.cell * rows as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 20))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(60)
        .build_cartesian_2d(x_range, y_range)
        .map_err(text_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .axis_desc_style((FONT, 18))
        .label_style((FONT, 14))
        .draw()
        .map_err(text_error)?;
    draw_cells(&mut chart, panel.origin, panel.cell, panel.size, &panel.values, |value| {
        colour_scale((value - low) / (high - low))
    })?;
    if !panel.outline.is_empty() {
        let mut closed: Vec<(f64, f64)> = panel.outline.iter().map(|p| (p[0], p[1])).collect();
        closed.push(closed[0]);
        chart.draw_series(LineSeries::new(closed, WHITE.stroke_width(2))).map_err(text_error)?;
    }
    Ok(())
}
