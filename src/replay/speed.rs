//! Squirmer speed |U_p| against time (Fig. 1a: a single squirmer approaching its steady speed),
//! with the mean over all squirmers of each frame.

use super::StatOutput;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use crate::geometry::norm;
use crate::simulation::records::ParticlesRecord;

/// At most this many squirmers (the lowest ids) get their own speed curve; the mean is over all.
pub const SQUIRMER_LIMIT: usize = 10;

/// Speeds per frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedSeries {
    /// Frame times.
    pub times: Vec<f64>,
    /// Mean |U_p| over all squirmers of each frame.
    pub mean_speed: Vec<f64>,
    /// (id, |U_p| per frame) for the first [`SQUIRMER_LIMIT`] squirmers.
    pub speeds: Vec<(u32, Vec<f64>)>,
}

/// Speeds of every frame.
pub fn compute(particles: &[ParticlesRecord]) -> SpeedSeries {
    let times = particles.iter().map(|frame| frame.time).collect();
    let mean_speed = particles
        .iter()
        .map(|frame| {
            let total: f64 = frame.particles.iter().map(|p| norm(p.velocity)).sum();
            total / frame.particles.len().max(1) as f64
        })
        .collect();
    let squirmers = particles.first().map(|f| f.particles.as_slice()).unwrap_or(&[]);
    let speeds = squirmers
        .iter()
        .take(SQUIRMER_LIMIT)
        .enumerate()
        .map(|(index, first)| {
            (
                first.id,
                particles
                    .iter()
                    .map(|frame| frame.particles.get(index).map_or(f64::NAN, |p| norm(p.velocity)))
                    .collect(),
            )
        })
        .collect();
    SpeedSeries { times, mean_speed, speeds }
}

/// Table `time,mean_speed,speed_<id>...` and speed against time.
pub fn output(series: &SpeedSeries) -> StatOutput {
    let mut columns = vec!["time".to_string(), "mean_speed".to_string()];
    columns.extend(series.speeds.iter().map(|(id, _)| format!("speed_{id}")));
    let mut table = Table { columns, rows: Vec::new() };
    for (frame, time) in series.times.iter().enumerate() {
        let mut row = vec![*time, series.mean_speed[frame]];
        row.extend(series.speeds.iter().map(|(_, speeds)| speeds[frame]));
        table.push_numbers(&row);
    }
    let mut curves = vec![Series {
        label: "mean over squirmers".into(),
        points: series.times.iter().zip(&series.mean_speed).map(|(t, s)| [*t, *s]).collect(),
        style: SeriesStyle::Line,
    }];
    if series.speeds.len() > 1 {
        for (id, speeds) in &series.speeds {
            curves.push(Series {
                label: format!("squirmer {id}"),
                points: series.times.iter().zip(speeds).map(|(t, s)| [*t, *s]).collect(),
                style: SeriesStyle::Line,
            });
        }
    }
    let panel = LinePanel {
        title: "Squirmer speed (Fig. 1a)".into(),
        x_label: "t".into(),
        y_label: "|U_p|".into(),
        x_log: false,
        y_log: false,
        series: curves,
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
