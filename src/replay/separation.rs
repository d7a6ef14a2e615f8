//! A pair of squirmers: their centre distance (minimum image) against time (inset of Fig. 2b)
//! and the y component of the hydrodynamic force F_H of Eq. (10) on each (inset of Fig. 2c). The
//! pair is the first two squirmers of the log (the two lowest ids).

use super::StatOutput;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use crate::geometry::PeriodicBox;
use crate::geometry::norm;
use crate::simulation::records::ParticlesRecord;

/// Distance and y forces of one pair per frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PairSeries {
    /// Ids of the pair.
    pub ids: [u32; 2],
    /// Frame times.
    pub times: Vec<f64>,
    /// Minimum-image centre distance.
    pub distance: Vec<f64>,
    /// F_H,y of each of the two.
    pub force_hydro_y: [Vec<f64>; 2],
}

/// The pair series; `None` with fewer than two squirmers.
pub fn compute(particles: &[ParticlesRecord], periodic: &PeriodicBox) -> Option<PairSeries> {
    let first = particles.first()?;
    if first.particles.len() < 2 {
        return None;
    }
    let ids = [first.particles[0].id, first.particles[1].id];
    let mut series =
        PairSeries { ids, times: Vec::new(), distance: Vec::new(), force_hydro_y: [Vec::new(), Vec::new()] };
    for frame in particles {
        let (Some(a), Some(b)) = (frame.particles.first(), frame.particles.get(1)) else {
            continue;
        };
        let d = periodic.separation(a.position, b.position);
        series.times.push(frame.time);
        series.distance.push(norm(d));
        series.force_hydro_y[0].push(a.force_hydro[1]);
        series.force_hydro_y[1].push(b.force_hydro[1]);
    }
    Some(series)
}

/// Table `time,separation,force_hydro_y_<a>,force_hydro_y_<b>` and two stacked panels.
pub fn output(series: &PairSeries) -> StatOutput {
    let [a, b] = series.ids;
    let mut table = Table::new(&["time", "separation"]);
    table.columns.push(format!("force_hydro_y_{a}"));
    table.columns.push(format!("force_hydro_y_{b}"));
    for (frame, time) in series.times.iter().enumerate() {
        table.push_numbers(&[
            *time,
            series.distance[frame],
            series.force_hydro_y[0][frame],
            series.force_hydro_y[1][frame],
        ]);
    }
    let curve = |values: &[f64]| series.times.iter().zip(values).map(|(t, v)| [*t, *v]).collect();
    let distance = LinePanel {
        title: format!("Separation of squirmers {a} and {b} (Fig. 2b inset)"),
        x_label: "t".into(),
        y_label: "distance / a".into(),
        x_log: false,
        y_log: false,
        series: vec![Series { label: "separation".into(), points: curve(&series.distance), style: SeriesStyle::Line }],
        join_runs: false,
    };
    let force = LinePanel {
        title: "y force F_H,y of Eq. (10) (Fig. 2c inset)".into(),
        x_label: "t".into(),
        y_label: "F_H,y".into(),
        x_log: false,
        y_log: false,
        series: vec![
            Series {
                label: format!("squirmer {a}"),
                points: curve(&series.force_hydro_y[0]),
                style: SeriesStyle::Line,
            },
            Series {
                label: format!("squirmer {b}"),
                points: curve(&series.force_hydro_y[1]),
                style: SeriesStyle::Line,
            },
        ],
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![distance, force]) }
}
