//! Bond order parameter of Sec. III B (colours of Fig. 4): for squirmer k,
//!
//! q6(k) = (1/6) sum_{j in six nearest neighbours of k} exp(i 6 alpha_kj),
//!
//! alpha_kj the angle of the in-plane minimum-image bond r_k - r_j from the x axis; |q6|^2 is 1
//! on a perfect hexagonal lattice and small in a disordered monolayer. exp(i 6 alpha) is computed
//! as ((dx + i dy)/|r|)^6, without trigonometry. Neighbours by a full scan, O(N^2) per frame.

use super::StatOutput;
use super::histogram::Histogram;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use crate::geometry::PeriodicBox;
use crate::simulation::records::ParticlesRecord;

/// Neighbours in the bond order.
pub const NEIGHBOURS: usize = 6;

/// |q6|^2 statistics over the frames.
#[derive(Debug, Clone, PartialEq)]
pub struct BondOrder {
    /// Distribution of |q6|^2 over all squirmers and frames, on [0, 1].
    pub distribution: Histogram,
    /// Mean |q6|^2.
    pub mean: f64,
}

/// |q6|^2 of each squirmer of one frame (needs more than six squirmers; otherwise empty).
pub fn frame_bond_order(positions: &[[f64; 3]], periodic: &PeriodicBox) -> Vec<f64> {
    if positions.len() <= NEIGHBOURS {
        return Vec::new();
    }
    let mut values = Vec::with_capacity(positions.len());
    for (k, centre) in positions.iter().enumerate() {
        // The six nearest as (squared distance, dx, dy), kept sorted by insertion.
        let mut nearest: Vec<(f64, f64, f64)> = Vec::with_capacity(NEIGHBOURS + 1);
        for (j, other) in positions.iter().enumerate() {
            if j == k {
                continue;
            }
            let d = periodic.separation(*other, *centre);
            let squared = d[0] * d[0] + d[1] * d[1];
            if nearest.len() == NEIGHBOURS && squared >= nearest[NEIGHBOURS - 1].0 {
                continue;
            }
            let place = nearest.partition_point(|entry| entry.0 <= squared);
            nearest.insert(place, (squared, d[0], d[1]));
            nearest.truncate(NEIGHBOURS);
        }
        let (mut real, mut imaginary) = (0.0, 0.0);
        for (squared, dx, dy) in &nearest {
            let length = squared.sqrt();
            if length == 0.0 {
                continue;
            }
            let (c, s) = (dx / length, dy / length);
            // (c + i s)^6 by squaring then cubing.
            let (c2, s2) = (c * c - s * s, 2.0 * c * s);
            let (c4, s4) = (c2 * c2 - s2 * s2, 2.0 * c2 * s2);
            real += c4 * c2 - s4 * s2;
            imaginary += c4 * s2 + s4 * c2;
        }
        real /= NEIGHBOURS as f64;
        imaginary /= NEIGHBOURS as f64;
        // |q6| <= 1; rounding may step past it.
        values.push((real * real + imaginary * imaginary).min(1.0));
    }
    values
}

/// |q6|^2 over every frame, binned in 20 bins on [0, 1].
pub fn compute(particles: &[ParticlesRecord], periodic: &PeriodicBox) -> BondOrder {
    let mut distribution = Histogram::new(0.0, 1.0, 20);
    let (mut sum, mut count) = (0.0, 0usize);
    for frame in particles {
        let positions: Vec<[f64; 3]> = frame.particles.iter().map(|p| p.position).collect();
        for value in &frame_bond_order(&positions, periodic) {
            distribution.add(*value);
            sum += value;
            count += 1;
        }
    }
    BondOrder { distribution, mean: if count > 0 { sum / count as f64 } else { f64::NAN } }
}

/// Table `q6_squared,probability_density` and the distribution.
pub fn output(order: &BondOrder) -> StatOutput {
    let mut table = Table::new(&["q6_squared", "probability_density"]);
    let centres = order.distribution.centres();
    let density = order.distribution.density();
    for (centre, value) in centres.iter().zip(&density) {
        table.push_numbers(&[*centre, *value]);
    }
    let panel = LinePanel {
        title: format!("Bond order |q6|^2 (Sec. III B, Fig. 4), mean {:.3}", order.mean),
        x_label: "|q6|^2".into(),
        y_label: "PDF".into(),
        x_log: false,
        y_log: false,
        series: vec![Series {
            label: "|q6|^2".into(),
            points: centres.iter().zip(&density).map(|(c, d)| [*c, *d]).collect(),
            style: SeriesStyle::LineMarkers,
        }],
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
