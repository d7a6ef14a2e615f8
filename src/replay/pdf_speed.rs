//! PDF of the squirmer speed |U_p| over all squirmers and frames (Fig. 9), in 50 bins from zero
//! to the largest speed seen.

use super::StatOutput;
use super::histogram::Histogram;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use crate::geometry::norm;
use crate::simulation::records::ParticlesRecord;

/// Histogram of |U_p|.
pub fn compute(particles: &[ParticlesRecord]) -> Histogram {
    let speeds = || particles.iter().flat_map(|frame| frame.particles.iter().map(|p| norm(p.velocity)));
    let largest = speeds().filter(|s| s.is_finite()).fold(0.0, f64::max);
    let mut histogram = Histogram::new(0.0, if largest > 0.0 { largest } else { 1.0 }, 50);
    speeds().for_each(|speed| histogram.add(speed));
    histogram
}

/// Table `speed,probability_density` and the PDF.
pub fn output(histogram: &Histogram) -> StatOutput {
    let mut table = Table::new(&["speed", "probability_density"]);
    let centres = histogram.centres();
    let density = histogram.density();
    for (centre, value) in centres.iter().zip(&density) {
        table.push_numbers(&[*centre, *value]);
    }
    let panel = LinePanel {
        title: "PDF of the squirmer speed |U_p| (Fig. 9)".into(),
        x_label: "|U_p|".into(),
        y_label: "PDF".into(),
        x_log: false,
        y_log: false,
        series: vec![Series {
            label: "|U_p|".into(),
            points: centres.iter().zip(&density).map(|(c, d)| [*c, *d]).collect(),
            style: SeriesStyle::LineMarkers,
        }],
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
