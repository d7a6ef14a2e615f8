//! The obstacle's migration against its opening angle (Fig. 11b inset): the time-averaged speed
//! <|U_cyl|> of the first obstacle (in-plane in a monolayer) and the slope of ln MSD against
//! ln tau fitted by least squares over every lag of the `msd` module, against the wedge's
//! opening angle gamma from run.toml (`NaN` for other shapes). One run gives one point; a sweep
//! over gamma is `squirm replay RUN --compare RUN2 RUN3 ... --stats migration`, which joins the
//! runs' points into one curve per quantity.

use super::StatOutput;
use super::msd::mean_square_displacement;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use crate::geometry::PeriodicBox;
use crate::simulation::records::ObstaclesRecord;

/// The migration of one obstacle over the window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Migration {
    /// Opening angle in degrees (`NaN` for a shape without one).
    pub opening_angle: f64,
    /// Mean |U| over the frames.
    pub mean_speed: f64,
    /// Least-squares slope of ln MSD against ln tau (2 ballistic, 1 diffusive).
    pub msd_slope: f64,
}

/// The first obstacle's migration; `opening_angle` in degrees.
pub fn compute(obstacles: &[ObstaclesRecord], periodic: &PeriodicBox, planar: bool, opening_angle: f64) -> Migration {
    let (mut times, mut wrapped, mut speed_sum) = (Vec::new(), Vec::new(), 0.0);
    for frame in obstacles {
        let Some(body) = frame.obstacles.first() else {
            continue;
        };
        let [u, v, w] = body.velocity;
        speed_sum += if planar { u.hypot(v) } else { (u * u + v * v + w * w).sqrt() };
        times.push(frame.time);
        wrapped.push(body.position);
    }
    let points = mean_square_displacement(&times, &periodic.unwrap(&wrapped), planar);
    let logs: Vec<(f64, f64)> =
        points.iter().filter(|p| p.lag_time > 0.0 && p.msd > 0.0).map(|p| (p.lag_time.ln(), p.msd.ln())).collect();
    let count = logs.len() as f64;
    let mean_x = logs.iter().map(|p| p.0).sum::<f64>() / count;
    let mean_y = logs.iter().map(|p| p.1).sum::<f64>() / count;
    let covariance: f64 = logs.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    let variance: f64 = logs.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    Migration {
        opening_angle,
        mean_speed: speed_sum / times.len().max(1) as f64,
        msd_slope: if logs.len() >= 2 && variance > 0.0 { covariance / variance } else { f64::NAN },
    }
}

/// Table `opening_angle,mean_speed,msd_slope` and two panels against gamma, joined over runs.
pub fn output(migration: &Migration) -> StatOutput {
    let mut table = Table::new(&["opening_angle", "mean_speed", "msd_slope"]);
    table.push_numbers(&[migration.opening_angle, migration.mean_speed, migration.msd_slope]);
    let panel = |title: &str, y_label: &str, label: &str, value: f64| LinePanel {
        title: title.into(),
        x_label: "opening angle gamma (degrees)".into(),
        y_label: y_label.into(),
        x_log: false,
        y_log: false,
        series: vec![Series {
            label: label.into(),
            points: vec![[migration.opening_angle, value]],
            style: SeriesStyle::LineMarkers,
        }],
        join_runs: true,
    };
    StatOutput {
        table,
        figure: Figure::Lines(vec![
            panel(
                "Mean migration speed of the obstacle (Fig. 11b inset)",
                "<|U_cyl|> / U0",
                "<|U_cyl|>",
                migration.mean_speed,
            ),
            panel("Slope of ln MSD against ln tau", "MSD slope", "MSD slope", migration.msd_slope),
        ]),
    }
}
