//! The flow across a monolayer (Fig. 4d, h): the vertical plane through the box (normal x or y)
//! at the last record in the time window as arrows of its in-plane velocity (u, w) over a map
//! of |u|, with the squirmers it cuts drawn as their cross sections; and, over every record of
//! the window, the mean fluid |u| against the distance |z - Lz/2| from the monolayer (Fig. 4h
//! inset), in bins one sample spacing wide.

use super::StatOutput;
use super::fields::{arrow_stride, view};
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::scene::{Arrows, Background, ColourBar, Item, Paint, Painted, ScenePanel};
use super::table::{Table, number};
use super::{ReplayError, nearest_frame};
use crate::geometry::norm;
use crate::simulation::records::{FieldPlaneRecord, ParticlesRecord};

/// Arrows along the longer side of the plane.
const ARROWS_ACROSS: usize = 40;

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// The scene of the last record of `planes` with the squirmers of the nearest /particles frame
/// (cut by the plane where their centre lies within a radius of it); `monolayer` is z = Lz/2.
pub fn snapshot(
    planes: &[FieldPlaneRecord],
    particles: &[ParticlesRecord],
    radius: f64,
    monolayer: f64,
) -> Result<StatOutput, ReplayError> {
    let record = planes.last().ok_or_else(|| ReplayError::BadData { what: "no vertical plane record".into() })?;
    let plane = view(record)?;
    let [a, b] = plane.axes;
    let count = plane.size[0] * plane.size[1];
    let mut table = Table::new(&[AXIS_NAMES[a], AXIS_NAMES[b], &format!("u_{}", AXIS_NAMES[a]), "u_z", "speed"]);
    let mut magnitude = Vec::with_capacity(count);
    for index in 0..count {
        let velocity = plane.velocity_at(index);
        let speed = norm(velocity);
        let position = plane.position(index);
        table.push_numbers(&[position[0], position[1], velocity[a], velocity[b], speed]);
        magnitude.push(if plane.is_fluid(index) { speed } else { f64::NAN });
    }
    let stride = arrow_stride(plane.size, ARROWS_ACROSS);
    let (tails, vectors) = plane.arrows(stride);
    let high = magnitude.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max);
    let low_corner = [plane.origin[0] - 0.5 * plane.spacing, plane.origin[1] - 0.5 * plane.spacing];
    let high_corner =
        [low_corner[0] + plane.spacing * plane.size[0] as f64, low_corner[1] + plane.spacing * plane.size[1] as f64];
    let mut items = vec![Painted {
        item: Item::Path(vec![[low_corner[0], monolayer], [high_corner[0], monolayer]]),
        paint: Paint::Black,
    }];
    if let Some(frame) = nearest_frame(particles, record.time) {
        for particle in &frame.particles {
            let off_plane = particle.position[plane.normal] - plane.coordinate;
            if off_plane.abs() < radius {
                items.push(Painted {
                    item: Item::Outline {
                        vertices: circle(
                            [particle.position[a], particle.position[b]],
                            (radius * radius - off_plane * off_plane).sqrt(),
                        ),
                        dashed: false,
                    },
                    paint: Paint::Black,
                });
            }
        }
    }
    let panel = ScenePanel {
        title: format!(
            "Flow across the monolayer, {} = {} at t = {} (Fig. 4d, h)",
            AXIS_NAMES[plane.normal],
            number(plane.coordinate),
            number(record.time)
        ),
        x_label: format!("{} / a", AXIS_NAMES[a]),
        y_label: format!("{} / a", AXIS_NAMES[b]),
        x_range: [low_corner[0], high_corner[0]],
        y_range: [low_corner[1], high_corner[1]],
        background: Some(Background { origin: low_corner, cell: plane.spacing, size: plane.size, values: magnitude }),
        arrows: Arrows {
            tails,
            vectors,
            spacing: plane.spacing * stride as f64,
            label: format!("(u_{}, u_z)", AXIS_NAMES[a]),
        },
        items,
        colour_bar: Some(ColourBar { label: "|u| / U0 (grey: solid)".into(), low: 0.0, high }),
        legend: vec![
            ("monolayer plane z = Lz/2".into(), Paint::Black),
            ("squirmers cut by the plane".into(), Paint::Black),
        ],
    };
    Ok(StatOutput { table, figure: Figure::Scenes(vec![panel]) })
}

fn circle(centre: [f64; 2], radius: f64) -> Vec<[f64; 2]> {
    (0..48)
        .map(|k| {
            let angle = 2.0 * std::f64::consts::PI * k as f64 / 48.0;
            [centre[0] + radius * libm::cos(angle), centre[1] + radius * libm::sin(angle)]
        })
        .collect()
}

/// Mean fluid |u| against distance from the monolayer, over every record.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedDecay {
    /// Mean |z - monolayer| of the samples in each bin.
    pub distance: Vec<f64>,
    /// Mean |u| of the fluid samples in each bin.
    pub mean_speed: Vec<f64>,
    /// Fluid samples in each bin (over all records).
    pub samples: Vec<usize>,
}

/// The decay of |u| away from the monolayer z = `monolayer`, from vertical plane records.
pub fn decay(planes: &[FieldPlaneRecord], monolayer: f64) -> Result<SpeedDecay, ReplayError> {
    let mut bins: Vec<(f64, f64, usize)> = Vec::new();
    for record in planes {
        let plane = view(record)?;
        for index in 0..plane.size[0] * plane.size[1] {
            if !plane.is_fluid(index) {
                continue;
            }
            let distance = (plane.position(index)[1] - monolayer).abs();
            let bin = (distance / plane.spacing).floor() as usize;
            if bins.len() <= bin {
                bins.resize(bin + 1, (0.0, 0.0, 0));
            }
            bins[bin].0 += distance;
            bins[bin].1 += norm(plane.velocity_at(index));
            bins[bin].2 += 1;
        }
    }
    let filled: Vec<&(f64, f64, usize)> = bins.iter().filter(|bin| bin.2 > 0).collect();
    Ok(SpeedDecay {
        distance: filled.iter().map(|bin| bin.0 / bin.2 as f64).collect(),
        mean_speed: filled.iter().map(|bin| bin.1 / bin.2 as f64).collect(),
        samples: filled.iter().map(|bin| bin.2).collect(),
    })
}

/// Table `distance,mean_speed,samples` and |u| against distance on a log axis.
pub fn decay_output(decay: &SpeedDecay) -> StatOutput {
    let mut table = Table::new(&["distance", "mean_speed", "samples"]);
    for ((distance, speed), samples) in decay.distance.iter().zip(&decay.mean_speed).zip(&decay.samples) {
        table.push_numbers(&[*distance, *speed, *samples as f64]);
    }
    let panel = LinePanel {
        title: "Decay of |u| away from the monolayer (Fig. 4h inset)".into(),
        x_label: "distance |z - Lz/2| / a".into(),
        y_label: "mean fluid |u| / U0".into(),
        x_log: false,
        y_log: true,
        series: vec![Series {
            label: "<|u|>".into(),
            points: decay.distance.iter().zip(&decay.mean_speed).map(|(d, u)| [*d, *u]).collect(),
            style: SeriesStyle::LineMarkers,
        }],
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
