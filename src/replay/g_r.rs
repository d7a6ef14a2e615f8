//! Pair distribution function g(r) of Eq. (31) (Figs. 3b and 8):
//!
//! g(r) = L_x L_y / (N (N - 1) S(r)) sum_m sum_{n != m} delta(r_mn - r),
//!
//! S(r) the area of the ring of radius r and width dr, delta(r_mn - r) = 1 when |r_mn - r| < dr/2.
//! In a monolayer r_mn is the in-plane minimum-image distance; without confinement the 3-D
//! analogue is used (box volume over shell volume). Time-averaged over frames by a binned pair
//! loop, O(N^2) per frame.

use super::StatOutput;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use crate::geometry::PeriodicBox;
use crate::simulation::records::ParticlesRecord;
use std::f64::consts::PI;

/// Binning of a distance statistic: rings `[k dr, (k + 1) dr)` up to `max_distance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceBins {
    /// Ring width dr.
    pub width: f64,
    /// Largest distance counted (half the box: beyond it the minimum image is ambiguous).
    pub max_distance: f64,
    /// In-plane distances (a monolayer) rather than 3-D.
    pub planar: bool,
}

impl DistanceBins {
    /// Number of rings.
    pub fn count(&self) -> usize {
        ((self.max_distance / self.width).floor() as usize).max(1)
    }

    /// Ring index of a squared distance, `None` past the last ring.
    pub fn index(&self, distance_squared: f64) -> Option<usize> {
        let scaled = distance_squared.sqrt() / self.width;
        (scaled.is_finite() && scaled < self.count() as f64).then_some(scaled as usize)
    }

    /// Centre of ring `index`.
    pub fn centre(&self, index: usize) -> f64 {
        (index as f64 + 0.5) * self.width
    }
}

/// g(r) at ring centres.
#[derive(Debug, Clone, PartialEq)]
pub struct PairDistribution {
    /// Ring centres.
    pub r: Vec<f64>,
    /// g at each ring.
    pub g: Vec<f64>,
    /// Frames averaged.
    pub frames: usize,
}

/// g(r) time-averaged over `particles` (frames with at least two squirmers).
pub fn compute(particles: &[ParticlesRecord], periodic: &PeriodicBox, bins: &DistanceBins) -> PairDistribution {
    let rings = bins.count();
    let mut g = vec![0.0; rings];
    let mut frames = 0;
    let measure = if bins.planar {
        periodic.length[0] * periodic.length[1]
    } else {
        periodic.length[0] * periodic.length[1] * periodic.length[2]
    };
    let mut counts = vec![0u64; rings];
    for frame in particles {
        let count = frame.particles.len();
        if count < 2 {
            continue;
        }
        counts.iter_mut().for_each(|c| *c = 0);
        for (m, first) in frame.particles.iter().enumerate() {
            for second in &frame.particles[m + 1..] {
                if let Some(index) = bins.index(periodic.distance_squared(first.position, second.position, bins.planar))
                {
                    counts[index] += 2;
                }
            }
        }
        let pairs = (count * (count - 1)) as f64;
        for (index, total) in counts.iter().enumerate() {
            let (inner, outer) = (index as f64 * bins.width, (index + 1) as f64 * bins.width);
            let ring = if bins.planar {
                PI * (outer * outer - inner * inner)
            } else {
                4.0 / 3.0 * PI * (outer.powi(3) - inner.powi(3))
            };
            g[index] += measure * *total as f64 / (pairs * ring);
        }
        frames += 1;
    }
    if frames > 0 {
        g.iter_mut().for_each(|value| *value /= frames as f64);
    }
    PairDistribution { r: (0..rings).map(|k| bins.centre(k)).collect(), g, frames }
}

/// Table `r,g` and g(r).
pub fn output(distribution: &PairDistribution) -> StatOutput {
    let mut table = Table::new(&["r", "g"]);
    for (r, g) in distribution.r.iter().zip(&distribution.g) {
        table.push_numbers(&[*r, *g]);
    }
    let panel = LinePanel {
        title: "Pair distribution g(r) (Eq. 31, Fig. 8)".into(),
        x_label: "r / a".into(),
        y_label: "g(r)".into(),
        x_log: false,
        y_log: false,
        series: vec![Series {
            label: "g(r)".into(),
            points: distribution.r.iter().zip(&distribution.g).map(|(r, g)| [*r, *g]).collect(),
            style: SeriesStyle::Line,
        }],
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
