//! Scenes: a plane of the box drawn to scale (equal axes), with what lies in it: a colour map of
//! one field component, velocity arrows, bodies as discs or outlines, paths with start and end
//! markers, and the box. One colour scale per scene, shown by a colour bar beside it; named
//! items (few bodies) get a legend there instead, so nothing covers the drawing. Used by the
//! trajectory plot, the co-moving flow of Fig. 1(b-d) and the monolayer flows of Fig. 4.

use super::plot::{FONT, PALETTE, colour_scale, draw_cells, draw_colour_bar, text_error};
use plotters::coord::Shift;
use plotters::prelude::*;

/// How an item is coloured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Paint {
    /// A value on the scene's colour bar.
    Scale(f64),
    /// The n-th colour of the qualitative palette (named in the legend).
    Palette(usize),
    /// Black (obstacles, the box, arrows).
    Black,
}

/// A point marker: where a path starts or ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerKind {
    /// An open circle.
    Start,
    /// A filled square.
    End,
}

/// One drawn item, in data coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// An open polyline.
    Path(Vec<[f64; 2]>),
    /// A closed outline; dashed for a body's start pose.
    Outline {
        /// Vertices, the first not repeated.
        vertices: Vec<[f64; 2]>,
        /// Dashed instead of solid.
        dashed: bool,
    },
    /// A filled disc with a thin black rim (a squirmer's cross section).
    Disc {
        /// Centre.
        centre: [f64; 2],
        /// Radius.
        radius: f64,
    },
    /// A marker at a point.
    Marker {
        /// Where.
        point: [f64; 2],
        /// Which symbol.
        kind: MarkerKind,
    },
}

/// An item with its colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Painted {
    /// What is drawn.
    pub item: Item,
    /// Its colour.
    pub paint: Paint,
}

/// A colour map on a regular grid under everything else.
#[derive(Debug, Clone, PartialEq)]
pub struct Background {
    /// Lower-left corner of cell (0, 0).
    pub origin: [f64; 2],
    /// Cell size.
    pub cell: f64,
    /// Cells along the two axes.
    pub size: [usize; 2],
    /// Values, first axis fastest, on the scene's colour bar; `NaN` is drawn grey (solid).
    pub values: Vec<f64>,
}

/// Velocity arrows: each drawn from its tail, scaled so that the longest is `spacing` long.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Arrows {
    /// Tails.
    pub tails: Vec<[f64; 2]>,
    /// In-plane vectors.
    pub vectors: Vec<[f64; 2]>,
    /// The drawn length of the longest arrow (the sampling distance, so arrows do not overlap).
    pub spacing: f64,
    /// What the vectors are, for the legend (e.g. "u - U, in-plane").
    pub label: String,
}

/// The colour bar: label and range of the values of `Paint::Scale` and the background.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourBar {
    /// Label, with units.
    pub label: String,
    /// Value at the bottom.
    pub low: f64,
    /// Value at the top.
    pub high: f64,
}

/// A plane drawn to scale.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenePanel {
    /// Caption: what and which figure of the paper.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// Drawn range of the horizontal axis.
    pub x_range: [f64; 2],
    /// Drawn range of the vertical axis.
    pub y_range: [f64; 2],
    /// Under everything.
    pub background: Option<Background>,
    /// Over the background.
    pub arrows: Arrows,
    /// Drawn in order over the arrows.
    pub items: Vec<Painted>,
    /// The scale of `Paint::Scale` and the background, drawn beside the scene.
    pub colour_bar: Option<ColourBar>,
    /// Legend entries beside the scene: text and colour (`Paint::Palette` items, markers, poses).
    pub legend: Vec<(String, Paint)>,
}

const PLOT_WIDTH: u32 = 760;
const SIDE_WIDTH: u32 = 230;

impl ScenePanel {
    /// Pixel height that keeps the axes equal at [`PLOT_WIDTH`], within sensible bounds.
    fn height(&self) -> u32 {
        let span_x = (self.x_range[1] - self.x_range[0]).abs().max(f64::MIN_POSITIVE);
        let span_y = (self.y_range[1] - self.y_range[0]).abs();
        let plot = (PLOT_WIDTH - 110) as f64 * span_y / span_x;
        (plot + 120.0).clamp(320.0, 1400.0) as u32
    }
}

fn rgb(paint: Paint, bar: Option<&ColourBar>) -> RGBColor {
    match paint {
        Paint::Scale(value) => {
            let (low, high) = bar.map_or((0.0, 1.0), |b| (b.low, b.high));
            let span = if high > low { high - low } else { 1.0 };
            colour_scale((value - low) / span)
        }
        Paint::Palette(index) => PALETTE[index % PALETTE.len()],
        Paint::Black => BLACK,
    }
}

/// Scenes side by side, one PNG.
pub(super) fn draw_scenes(path: &std::path::Path, scenes: &[ScenePanel]) -> Result<(), String> {
    let columns = scenes.len().max(1) as u32;
    let height = scenes.iter().map(ScenePanel::height).max().unwrap_or(600);
    let root = BitMapBackend::new(path, ((PLOT_WIDTH + SIDE_WIDTH) * columns, height)).into_drawing_area();
    root.fill(&WHITE).map_err(text_error)?;
    for (scene, area) in scenes.iter().zip(root.split_evenly((1, columns as usize)).iter()) {
        let (plot, side) = area.split_horizontally(PLOT_WIDTH);
        draw_scene(&plot, scene)?;
        draw_side(&side, scene)?;
    }
    root.present().map_err(text_error)
}

fn draw_scene(area: &DrawingArea<BitMapBackend, Shift>, scene: &ScenePanel) -> Result<(), String> {
    let bar = scene.colour_bar.as_ref();
    let mut chart = ChartBuilder::on(area)
        .caption(&scene.title, (FONT, 20))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(62)
        .build_cartesian_2d(scene.x_range[0]..scene.x_range[1], scene.y_range[0]..scene.y_range[1])
        .map_err(text_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(scene.x_label.as_str())
        .y_desc(scene.y_label.as_str())
        .axis_desc_style((FONT, 18))
        .label_style((FONT, 14))
        .draw()
        .map_err(text_error)?;
    if let Some(background) = &scene.background {
        draw_cells(&mut chart, background.origin, background.cell, background.size, &background.values, |value| {
            rgb(Paint::Scale(value), bar)
        })?;
    }
    let longest = scene.arrows.vectors.iter().map(|v| v[0].hypot(v[1])).filter(|l| l.is_finite()).fold(0.0, f64::max);
    if longest > 0.0 {
        let scale = scene.arrows.spacing / longest;
        for (tail, vector) in scene.arrows.tails.iter().zip(&scene.arrows.vectors) {
            let [dx, dy] = [vector[0] * scale, vector[1] * scale];
            if !(dx.is_finite() && dy.is_finite()) || dx.hypot(dy) < 1e-3 * scene.arrows.spacing {
                continue;
            }
            let head = [tail[0] + dx, tail[1] + dy];
            // Two barbs at +-25 degrees, a third of the arrow long.
            let (c, s) = (0.906_307_787_036_65, 0.422_618_261_740_7);
            let barb = |sign: f64| (head[0] - (c * dx - sign * s * dy) / 3.0, head[1] - (sign * s * dx + c * dy) / 3.0);
            let style = BLACK.stroke_width(1);
            chart
                .draw_series([
                    PathElement::new(vec![(tail[0], tail[1]), (head[0], head[1])], style),
                    PathElement::new(vec![barb(1.0), (head[0], head[1]), barb(-1.0)], style),
                ])
                .map_err(text_error)?;
        }
    }
    for painted in &scene.items {
        let colour = rgb(painted.paint, bar);
        match &painted.item {
            Item::Path(points) => {
                let points: Vec<(f64, f64)> =
                    points.iter().filter(|p| p[0].is_finite() && p[1].is_finite()).map(|p| (p[0], p[1])).collect();
                chart.draw_series(LineSeries::new(points, colour.stroke_width(2))).map_err(text_error)?;
            }
            Item::Outline { vertices, dashed } => {
                let mut closed: Vec<(f64, f64)> = vertices.iter().map(|p| (p[0], p[1])).collect();
                if let Some(first) = closed.first().copied() {
                    closed.push(first);
                }
                let style = colour.stroke_width(2);
                if *dashed {
                    chart.draw_series(DashedLineSeries::new(closed, 6, 4, style)).map_err(text_error)?;
                } else {
                    chart.draw_series(LineSeries::new(closed, style)).map_err(text_error)?;
                }
            }
            Item::Disc { centre, radius } => {
                let rim: Vec<(f64, f64)> = (0..32)
                    .map(|k| {
                        let angle = 2.0 * std::f64::consts::PI * k as f64 / 32.0;
                        (centre[0] + radius * libm::cos(angle), centre[1] + radius * libm::sin(angle))
                    })
                    .collect();
                let mut closed = rim.clone();
                closed.push(rim[0]);
                chart.draw_series(std::iter::once(Polygon::new(rim, colour.filled()))).map_err(text_error)?;
                chart.draw_series(LineSeries::new(closed, BLACK.stroke_width(1))).map_err(text_error)?;
            }
            Item::Marker { point, kind } => {
                let at = (point[0], point[1]);
                match kind {
                    MarkerKind::Start => chart
                        .draw_series(std::iter::once(Circle::new(at, 5, colour.stroke_width(2))))
                        .map_err(text_error)?,
                    MarkerKind::End => chart
                        .draw_series(std::iter::once(
                            EmptyElement::at(at) + Rectangle::new([(-4, -4), (4, 4)], colour.filled()),
                        ))
                        .map_err(text_error)?,
                };
            }
        }
    }
    Ok(())
}

/// Beside the scene: the colour bar and below it the legend.
fn draw_side(area: &DrawingArea<BitMapBackend, Shift>, scene: &ScenePanel) -> Result<(), String> {
    let (_, height) = area.dim_in_pixel();
    let legend_rows = scene.legend.len() as u32 + 2 * u32::from(!scene.arrows.label.is_empty());
    let legend_height = (24 * legend_rows + 20).min(height / 2);
    let (bar_area, legend_area) = area.split_vertically(height - legend_height);
    if let Some(bar) = &scene.colour_bar {
        let (low, high) = if bar.high > bar.low { (bar.low, bar.high) } else { (bar.low, bar.low + 1.0) };
        draw_colour_bar(&bar_area.margin(50, 20, 0, 60), &bar.label, low, high)?;
    }
    let bar = scene.colour_bar.as_ref();
    let mut row = 10;
    let entry = |text: &str, row: i32| Text::new(text.to_string(), (34, row - 7), (FONT, 14));
    if !scene.arrows.label.is_empty() {
        let longest =
            scene.arrows.vectors.iter().map(|v| v[0].hypot(v[1])).filter(|l| l.is_finite()).fold(0.0, f64::max);
        legend_area.draw(&PathElement::new(vec![(6, row), (26, row)], BLACK.stroke_width(1))).map_err(text_error)?;
        legend_area.draw(&entry(&scene.arrows.label, row)).map_err(text_error)?;
        row += 24;
        legend_area.draw(&entry(&format!("longest arrow: {longest:.3} U0"), row)).map_err(text_error)?;
        row += 24;
    }
    for (text, paint) in &scene.legend {
        legend_area
            .draw(&PathElement::new(vec![(6, row), (26, row)], rgb(*paint, bar).stroke_width(3)))
            .map_err(text_error)?;
        legend_area.draw(&entry(text, row)).map_err(text_error)?;
        row += 24;
    }
    Ok(())
}
