//! `summary.json`: what a replay used (time window, frame counts, the field plane) and the
//! headline numbers: the concentration, the time-averaged squirmer speed, and for each obstacle
//! its mean migration speed <|U|> (inset of Fig. 11b), mean velocity and forces, and net
//! (unwrapped) displacement.

use super::mean_speeds::{mean_fluid_speed, mean_particle_speed};
use super::{ReplayError, ReplayInput, StatName, TimeWindow, concentration};
use crate::geometry::PeriodicBox;
use crate::simulation::records::{FieldPlaneRecord, ObstaclesRecord, ParticlesRecord};
use serde::Serialize;

/// The records a replay used, after its time window.
#[derive(Debug, Clone, Copy)]
pub struct WindowedRecords<'a> {
    /// The run's box.
    pub periodic: PeriodicBox,
    /// Monolayer (2-D statistics).
    pub planar: bool,
    /// `/particles` inside the window.
    pub particles: &'a [ParticlesRecord],
    /// `/obstacles` inside the window.
    pub obstacles: &'a [ObstaclesRecord],
    /// Records of the monolayer plane inside the window.
    pub plane: &'a [FieldPlaneRecord],
    /// Its name.
    pub plane_name: Option<&'a str>,
}

/// The requested window and the times of the frames actually used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowSummary {
    /// `--from`, if given.
    pub from: Option<f64>,
    /// `--to`, if given.
    pub to: Option<f64>,
    /// Earliest frame time used.
    pub first_time: Option<f64>,
    /// Latest frame time used.
    pub last_time: Option<f64>,
}

/// Frames used per channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameCounts {
    /// `/diagnostics` messages inside the window.
    pub diagnostics: usize,
    /// `/particles` frames.
    pub particles: usize,
    /// `/obstacles` frames.
    pub obstacles: usize,
    /// Frames of the monolayer field plane.
    pub fields: usize,
}

/// Headline numbers of one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleSummary {
    /// Obstacle id.
    pub id: u32,
    /// "sphere" | "cylinder" | "wedge".
    pub shape: String,
    /// <|U|>: time-averaged migration speed (inset of Fig. 11b).
    pub mean_migration_speed: f64,
    /// Time-averaged velocity.
    pub mean_velocity: [f64; 3],
    /// Time-averaged hydrodynamic force F_H.
    pub mean_force_hydro: [f64; 3],
    /// Time-averaged collision force F_C.
    pub mean_force_collision: [f64; 3],
    /// Last minus first centre of mass, unwrapped across periodic boundaries.
    pub net_displacement: [f64; 3],
    /// |net_displacement| (the end-to-end distance of Fig. 11a).
    pub end_to_end_distance: f64,
}

/// Everything in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplaySummary {
    /// Statistics written, in order.
    pub stats: Vec<String>,
    /// Time window.
    pub window: WindowSummary,
    /// Frames used.
    pub frames: FrameCounts,
    /// The field plane used for C_uu, the PDF of u' and <|u|>.
    pub field_plane: Option<String>,
    /// Squirmers in the run.
    pub squirmers: usize,
    /// "area_fraction" (monolayer) or "volume_fraction".
    pub concentration_kind: String,
    /// The concentration phi.
    pub concentration: f64,
    /// <mean |U_p|> (`null` without squirmers).
    pub mean_particle_speed: Option<f64>,
    /// <mean |u|> over the fluid of the plane, when `mean_speeds` was computed.
    pub mean_fluid_speed: Option<f64>,
    /// Each obstacle.
    pub obstacles: Vec<ObstacleSummary>,
    /// Scheduled steps missing from the log, per channel (empty when the log is complete).
    pub log_gaps: Vec<crate::log::LogGap>,
}

fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

fn mean_of(vectors: impl Iterator<Item = [f64; 3]>) -> [f64; 3] {
    let mut sum = [0.0; 3];
    let mut count = 0usize;
    for vector in vectors {
        for axis in 0..3 {
            sum[axis] += vector[axis];
        }
        count += 1;
    }
    sum.map(|total| if count > 0 { total / count as f64 } else { f64::NAN })
}

/// Summary of the obstacles of `obstacles` (frames listing the same bodies).
pub fn obstacle_summaries(obstacles: &[ObstaclesRecord], periodic: &PeriodicBox) -> Vec<ObstacleSummary> {
    let bodies = obstacles.first().map(|frame| frame.obstacles.as_slice()).unwrap_or(&[]);
    bodies
        .iter()
        .enumerate()
        .map(|(index, body)| {
            let records = || obstacles.iter().filter_map(move |frame| frame.obstacles.get(index));
            let speeds: Vec<f64> = records()
                .map(|o| {
                    (o.velocity[0] * o.velocity[0] + o.velocity[1] * o.velocity[1] + o.velocity[2] * o.velocity[2])
                        .sqrt()
                })
                .collect();
            let wrapped: Vec<[f64; 3]> = records().map(|o| o.position).collect();
            let path = periodic.unwrap(&wrapped);
            let net = match (path.first(), path.last()) {
                (Some(first), Some(last)) => [last[0] - first[0], last[1] - first[1], last[2] - first[2]],
                _ => [0.0; 3],
            };
            ObstacleSummary {
                id: body.id,
                shape: body.shape.clone(),
                mean_migration_speed: speeds.iter().sum::<f64>() / speeds.len().max(1) as f64,
                mean_velocity: mean_of(records().map(|o| o.velocity)),
                mean_force_hydro: mean_of(records().map(|o| o.force_hydro)),
                mean_force_collision: mean_of(records().map(|o| o.force_collision)),
                net_displacement: net,
                end_to_end_distance: (net[0] * net[0] + net[1] * net[1] + net[2] * net[2]).sqrt(),
            }
        })
        .collect()
}

/// The summary of one replay.
pub fn compute(
    input: &ReplayInput,
    records: &WindowedRecords,
    window: TimeWindow,
    stats: &[StatName],
) -> Result<ReplaySummary, ReplayError> {
    let times = records
        .particles
        .iter()
        .map(|r| r.time)
        .chain(records.obstacles.iter().map(|r| r.time))
        .chain(records.plane.iter().map(|r| r.time));
    let (first_time, last_time) = times.fold((None, None), |(low, high): (Option<f64>, Option<f64>), time| {
        (Some(low.map_or(time, |l| l.min(time))), Some(high.map_or(time, |h| h.max(time))))
    });
    let squirmers = records.particles.first().map_or(0, |frame| frame.particles.len());
    let mean_fluid =
        if stats.contains(&StatName::MeanSpeeds) { finite(mean_fluid_speed(records.plane)?) } else { None };
    Ok(ReplaySummary {
        stats: stats.iter().map(|s| s.name().to_string()).collect(),
        window: WindowSummary { from: window.from, to: window.to, first_time, last_time },
        frames: FrameCounts {
            diagnostics: input.diagnostics.iter().filter(|d| window.contains(d.time)).count(),
            particles: records.particles.len(),
            obstacles: records.obstacles.len(),
            fields: records.plane.len(),
        },
        field_plane: records.plane_name.map(str::to_string),
        squirmers,
        concentration_kind: if records.planar { "area_fraction".into() } else { "volume_fraction".into() },
        concentration: concentration(&input.config, squirmers, records.planar),
        mean_particle_speed: finite(mean_particle_speed(records.particles)),
        mean_fluid_speed: mean_fluid,
        obstacles: obstacle_summaries(records.obstacles, &records.periodic),
        log_gaps: input.gaps.clone(),
    })
}
