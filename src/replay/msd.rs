//! Mean-square displacement of an obstacle's centre of mass (Fig. 11b), from its path unwrapped
//! across periodic boundaries:
//!
//! MSD(tau) = mean over origins t of |x(t + tau) - x(t)|^2,
//!
//! in the x-y plane for a monolayer (so a random walk gives 4 D tau), in 3-D otherwise, with the
//! local log-log slope d ln MSD / d ln tau (2 ballistic, 1 diffusive). Lags: every frame up to
//! 20, then growing by 10 % a step, up to half the series.

use super::StatOutput;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use crate::geometry::PeriodicBox;
use crate::simulation::records::ObstaclesRecord;

/// One lag of the MSD curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MsdPoint {
    /// tau: mean over origins of t(i + lag) - t(i).
    pub lag_time: f64,
    /// MSD at that lag.
    pub msd: f64,
    /// d ln MSD / d ln tau from the neighbouring lags (`NaN` where undefined).
    pub local_slope: f64,
}

/// The MSD curve of one obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleMsd {
    /// Obstacle id.
    pub id: u32,
    /// Curve, by increasing lag.
    pub points: Vec<MsdPoint>,
}

/// Lags in frames for a series of `frames` frames.
pub fn lags(frames: usize) -> Vec<usize> {
    let largest = (frames.saturating_sub(1) / 2).max(usize::from(frames >= 2));
    let mut lags = Vec::new();
    let mut lag = 1usize;
    while lag <= largest {
        lags.push(lag);
        lag = if lag < 20 { lag + 1 } else { (lag as f64 * 1.1).ceil() as usize };
    }
    lags
}

/// MSD of an unwrapped path sampled at `times`.
pub fn mean_square_displacement(times: &[f64], path: &[[f64; 3]], planar: bool) -> Vec<MsdPoint> {
    let frames = times.len().min(path.len());
    let mut points: Vec<MsdPoint> = lags(frames)
        .into_iter()
        .map(|lag| {
            let origins = frames - lag;
            let (mut squares, mut elapsed) = (0.0, 0.0);
            for i in 0..origins {
                let d = [path[i + lag][0] - path[i][0], path[i + lag][1] - path[i][1], path[i + lag][2] - path[i][2]];
                squares += d[0] * d[0] + d[1] * d[1] + if planar { 0.0 } else { d[2] * d[2] };
                elapsed += times[i + lag] - times[i];
            }
            MsdPoint { lag_time: elapsed / origins as f64, msd: squares / origins as f64, local_slope: f64::NAN }
        })
        .collect();
    let logs: Vec<(f64, f64)> = points.iter().map(|p| (p.lag_time.ln(), p.msd.ln())).collect();
    for j in 0..points.len() {
        let (before, after) = (j.saturating_sub(1), (j + 1).min(points.len() - 1));
        let (tau_0, msd_0) = logs[before];
        let (tau_1, msd_1) = logs[after];
        let slope = (msd_1 - msd_0) / (tau_1 - tau_0);
        points[j].local_slope = if slope.is_finite() { slope } else { f64::NAN };
    }
    points
}

/// MSD of every obstacle.
pub fn compute(obstacles: &[ObstaclesRecord], periodic: &PeriodicBox, planar: bool) -> Vec<ObstacleMsd> {
    let bodies = obstacles.first().map(|f| f.obstacles.as_slice()).unwrap_or(&[]);
    bodies
        .iter()
        .enumerate()
        .map(|(index, body)| {
            let (times, wrapped): (Vec<f64>, Vec<[f64; 3]>) =
                obstacles.iter().filter_map(|frame| Some((frame.time, frame.obstacles.get(index)?.position))).unzip();
            ObstacleMsd { id: body.id, points: mean_square_displacement(&times, &periodic.unwrap(&wrapped), planar) }
        })
        .collect()
}

/// Table `obstacle,lag_time,msd,local_slope` and the log-log MSD with slope-2 and slope-1
/// guides through its first point.
pub fn output(curves: &[ObstacleMsd]) -> StatOutput {
    let mut table = Table::new(&["obstacle", "lag_time", "msd", "local_slope"]);
    let mut series = Vec::new();
    for curve in curves {
        for point in &curve.points {
            table.push_numbers(&[curve.id as f64, point.lag_time, point.msd, point.local_slope]);
        }
        series.push(Series {
            label: format!("obstacle {}", curve.id),
            points: curve.points.iter().map(|p| [p.lag_time, p.msd]).collect(),
            style: SeriesStyle::LineMarkers,
        });
    }
    if let Some(first) = curves.first().and_then(|c| {
        let positive: Vec<&MsdPoint> = c.points.iter().filter(|p| p.msd > 0.0 && p.lag_time > 0.0).collect();
        Some((*positive.first()?, *positive.last()?))
    }) {
        let (start, end) = first;
        for (exponent, label) in [(2.0, "slope 2 (ballistic)"), (1.0, "slope 1 (diffusive)")] {
            let at_end = start.msd * (end.lag_time / start.lag_time).powf(exponent);
            series.push(Series {
                label: label.into(),
                points: vec![[start.lag_time, start.msd], [end.lag_time, at_end]],
                style: SeriesStyle::Dashed,
            });
        }
    }
    let panel = LinePanel {
        title: "Obstacle mean-square displacement (Fig. 11b)".into(),
        x_label: "lag time tau".into(),
        y_label: "MSD".into(),
        x_log: true,
        y_log: true,
        series,
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
