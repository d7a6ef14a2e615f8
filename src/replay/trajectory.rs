//! Trajectories of squirmers and obstacles, unwrapped across periodic boundaries: the pair paths
//! of Fig. 2(a-c) and the obstacle's centre-of-mass path of Fig. 11(a).

use super::StatOutput;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::{Table, number};
use crate::geometry::PeriodicBox;
use crate::simulation::records::{ObstaclesRecord, ParticlesRecord};

/// At most this many squirmers (the lowest ids) get a trajectory: a paper figure shows one pair,
/// and all 200 of a suspension over 10^4 frames would be a table of hundreds of megabytes.
pub const SQUIRMER_LIMIT: usize = 10;

/// One body's unwrapped path.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// "squirmer" or "obstacle".
    pub body: &'static str,
    /// The body's id in the log.
    pub id: u32,
    /// Times of the frames.
    pub times: Vec<f64>,
    /// Unwrapped positions at those times.
    pub positions: Vec<[f64; 3]>,
}

/// Unwrapped tracks of every obstacle and of the first [`SQUIRMER_LIMIT`] squirmers. Frames must
/// list the same bodies in the same order (the replay checks this first).
pub fn compute(particles: &[ParticlesRecord], obstacles: &[ObstaclesRecord], periodic: &PeriodicBox) -> Vec<Track> {
    let mut tracks = Vec::new();
    for (index, first) in obstacles.first().map(|f| f.obstacles.as_slice()).unwrap_or(&[]).iter().enumerate() {
        let (times, wrapped): (Vec<f64>, Vec<[f64; 3]>) =
            obstacles.iter().filter_map(|frame| Some((frame.time, frame.obstacles.get(index)?.position))).unzip();
        tracks.push(Track { body: "obstacle", id: first.id, times, positions: periodic.unwrap(&wrapped) });
    }
    let squirmers = particles.first().map(|f| f.particles.as_slice()).unwrap_or(&[]);
    for (index, first) in squirmers.iter().take(SQUIRMER_LIMIT).enumerate() {
        let (times, wrapped): (Vec<f64>, Vec<[f64; 3]>) =
            particles.iter().filter_map(|frame| Some((frame.time, frame.particles.get(index)?.position))).unzip();
        tracks.push(Track { body: "squirmer", id: first.id, times, positions: periodic.unwrap(&wrapped) });
    }
    tracks
}

/// Table `body,id,time,x,y,z` and the x-y paths.
pub fn output(tracks: &[Track]) -> StatOutput {
    let mut table = Table::new(&["body", "id", "time", "x", "y", "z"]);
    let mut series = Vec::new();
    for track in tracks {
        for (time, position) in track.times.iter().zip(&track.positions) {
            table.rows.push(vec![
                track.body.to_string(),
                track.id.to_string(),
                number(*time),
                number(position[0]),
                number(position[1]),
                number(position[2]),
            ]);
        }
        series.push(Series {
            label: format!("{} {}", track.body, track.id),
            points: track.positions.iter().map(|p| [p[0], p[1]]).collect(),
            style: SeriesStyle::Line,
        });
    }
    let panel = LinePanel {
        title: "Trajectories, unwrapped (Fig. 2, Fig. 11a)".into(),
        x_label: "x / a".into(),
        y_label: "y / a".into(),
        x_log: false,
        y_log: false,
        series,
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
