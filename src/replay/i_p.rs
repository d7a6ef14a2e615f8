//! Particle velocity correlation I_p(r) of Eq. (32) (Fig. 7):
//!
//! I_p(r) = < mean_pairs U_p(x) . U_p(x + r) > / < mean_particles |U_p|^2 >,
//!
//! the numerator a mean over all pairs whose (minimum-image) distance falls in the ring about r,
//! the denominator over all squirmers, both over all frames. Rings without pairs (r below
//! contact, about 2a) are `NaN`.

use super::StatOutput;
use super::g_r::DistanceBins;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use crate::geometry::PeriodicBox;
use crate::geometry::dot;
use crate::simulation::records::ParticlesRecord;

/// I_p at ring centres.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityCorrelation {
    /// Ring centres.
    pub r: Vec<f64>,
    /// I_p at each ring, `NaN` where no pair fell.
    pub correlation: Vec<f64>,
    /// Pairs counted in each ring over all frames.
    pub pairs: Vec<u64>,
}

/// I_p over all frames.
pub fn compute(particles: &[ParticlesRecord], periodic: &PeriodicBox, bins: &DistanceBins) -> VelocityCorrelation {
    let rings = bins.count();
    let mut products = vec![0.0; rings];
    let mut pairs = vec![0u64; rings];
    let (mut squares, mut samples) = (0.0, 0u64);
    for frame in particles {
        for (m, first) in frame.particles.iter().enumerate() {
            squares += dot(first.velocity, first.velocity);
            samples += 1;
            for second in &frame.particles[m + 1..] {
                if let Some(index) = bins.index(periodic.distance_squared(first.position, second.position, bins.planar))
                {
                    products[index] += dot(first.velocity, second.velocity);
                    pairs[index] += 1;
                }
            }
        }
    }
    let mean_square = squares / samples.max(1) as f64;
    let correlation = products
        .iter()
        .zip(&pairs)
        .map(|(sum, count)| if *count > 0 && mean_square > 0.0 { sum / *count as f64 / mean_square } else { f64::NAN })
        .collect();
    VelocityCorrelation { r: (0..rings).map(|k| bins.centre(k)).collect(), correlation, pairs }
}

/// Table `r,i_p,pairs` and I_p(r).
pub fn output(correlation: &VelocityCorrelation) -> StatOutput {
    let mut table = Table::new(&["r", "i_p", "pairs"]);
    for (k, r) in correlation.r.iter().enumerate() {
        table.push_numbers(&[*r, correlation.correlation[k], correlation.pairs[k] as f64]);
    }
    let panel = LinePanel {
        title: "Particle velocity correlation I_p (Eq. 32, Fig. 7)".into(),
        x_label: "r / a".into(),
        y_label: "I_p(r)".into(),
        x_log: false,
        y_log: false,
        series: vec![Series {
            label: "I_p".into(),
            points: correlation.r.iter().zip(&correlation.correlation).map(|(r, c)| [*r, *c]).collect(),
            style: SeriesStyle::Line,
        }],
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
