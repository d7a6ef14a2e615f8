//! PDF of the in-plane velocity fluctuation (Fig. 5): u' = u - <mean u>, normalized by
//! sigma' = sqrt(<mean u'^2>), the means over fluid samples of the monolayer plane (cell centres
//! outside every body by the logged solid mask, so the fictitious fluid inside particles is
//! left out, as the paper does) and over frames. The table gives sigma' x PDF against u'/sigma'
//! with the standard Gaussian for reference. Two passes over the records: moments, then counts.

use super::fields::check_plane;
use super::histogram::Histogram;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use super::{ReplayError, StatOutput};
use crate::simulation::records::FieldPlaneRecord;
use std::f64::consts::PI;

/// Largest |u'/sigma'| binned.
pub const RANGE: f64 = 6.0;

/// The PDF of u'/sigma'.
#[derive(Debug, Clone, PartialEq)]
pub struct FluctuationPdf {
    /// <mean u> over fluid samples.
    pub mean: f64,
    /// sigma'.
    pub sigma: f64,
    /// Counts of u'/sigma' on [-RANGE, RANGE]; all zero when sigma' is zero.
    pub histogram: Histogram,
    /// Fluid samples used.
    pub samples: u64,
}

/// The PDF over all records of one z plane.
pub fn compute(planes: &[FieldPlaneRecord]) -> Result<FluctuationPdf, ReplayError> {
    // Shifted sums (by the first fluid value) keep the variance accurate for a large mean flow.
    let (mut shift, mut sum, mut sum_squares, mut samples) = (None, 0.0, 0.0, 0u64);
    for record in planes {
        let plane = check_plane(record)?;
        for (index, u) in plane.u.iter().enumerate() {
            if plane.is_fluid(index) {
                let reference = *shift.get_or_insert(*u);
                sum += u - reference;
                sum_squares += (u - reference) * (u - reference);
                samples += 1;
            }
        }
    }
    let mut histogram = Histogram::new(-RANGE, RANGE, 60);
    if samples == 0 {
        return Ok(FluctuationPdf { mean: f64::NAN, sigma: f64::NAN, histogram, samples });
    }
    let count = samples as f64;
    let mean_shifted = sum / count;
    let mean = shift.unwrap_or(0.0) + mean_shifted;
    let sigma = (sum_squares / count - mean_shifted * mean_shifted).max(0.0).sqrt();
    if sigma > 0.0 {
        for record in planes {
            let plane = check_plane(record)?;
            for (index, u) in plane.u.iter().enumerate() {
                if plane.is_fluid(index) {
                    histogram.add((u - mean) / sigma);
                }
            }
        }
    }
    Ok(FluctuationPdf { mean, sigma, histogram, samples })
}

/// Table `u_over_sigma,sigma_times_pdf,gaussian` and the PDF over the Gaussian.
pub fn output(pdf: &FluctuationPdf) -> StatOutput {
    let mut table = Table::new(&["u_over_sigma", "sigma_times_pdf", "gaussian"]);
    let centres = pdf.histogram.centres();
    let density = pdf.histogram.density();
    let gaussian: Vec<f64> = centres.iter().map(|x| libm::exp(-0.5 * x * x) / (2.0 * PI).sqrt()).collect();
    for k in 0..centres.len() {
        table.push_numbers(&[centres[k], density[k], gaussian[k]]);
    }
    let panel = LinePanel {
        title: "PDF of the velocity fluctuation u'/sigma' (Fig. 5)".into(),
        x_label: "u' / sigma'".into(),
        y_label: "sigma' x PDF".into(),
        x_log: false,
        y_log: false,
        series: vec![
            Series {
                label: "fluid outside the bodies".into(),
                points: centres.iter().zip(&density).map(|(x, p)| [*x, *p]).collect(),
                style: SeriesStyle::LineMarkers,
            },
            Series {
                label: "Gaussian".into(),
                points: centres.iter().zip(&gaussian).map(|(x, p)| [*x, *p]).collect(),
                style: SeriesStyle::Dashed,
            },
        ],
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
