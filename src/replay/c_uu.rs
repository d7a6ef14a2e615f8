//! Fluid velocity correlation C_uu(r) of Eq. (30) (Figs. 3a and 6):
//!
//! C_uu(r) = < mean_x u(x + r, t) . u(x, t) > / < mean_x |u(x, t)|^2 >,
//!
//! the overbar a spatial mean over the fluid of the monolayer plane, the angle brackets a time
//! mean, u the in-plane velocity (u, v) on the logged z plane. "Fluid" is the real fluid: pairs
//! with either end inside a body (the fictitious fluid of the DF/FD method, by the logged solid
//! mask) are left out, as the paper does for the PDF of Fig. 5, so that C_uu, `pdf_u` and
//! `mean_speeds` describe the same flow. With the fluid mask m, the mean over fluid pairs at
//! separation r is A[m u](r) / A[m](r), A[f](r) = mean_x f(x + r) f(x) the periodic
//! autocorrelation, computed for every r at once through 2-D FFTs (Wiener-Khinchin:
//! A[f] = IFFT(|FFT f|^2) / n^2 for n samples), summed over frames; C_uu is that ratio over its
//! value at r = 0, then averaged over the separations in rings of width one sample spacing. The
//! FFTs use rustfft's scalar planner, so no CPU-feature choice of kernel can change a bit.

use super::fields::check_plane;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use super::{ReplayError, StatOutput};
use crate::simulation::records::FieldPlaneRecord;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlannerScalar};
use std::sync::Arc;

/// C_uu radially, and along the two in-plane axes.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityCorrelation {
    /// Ring centres r = k * spacing, k = 0, 1, ... up to half the shorter side.
    pub r: Vec<f64>,
    /// Ring mean of C_uu.
    pub radial: Vec<f64>,
    /// C_uu at separation (r, 0), `NaN` past half the x side.
    pub along_x: Vec<f64>,
    /// C_uu at separation (0, r), `NaN` past half the y side.
    pub along_y: Vec<f64>,
    /// Frames averaged.
    pub frames: usize,
}

/// 2-D transforms of one plane size, rows (x) then columns (y).
struct PlaneTransform {
    size: [usize; 2],
    rows_forward: Arc<dyn Fft<f64>>,
    columns_forward: Arc<dyn Fft<f64>>,
    rows_inverse: Arc<dyn Fft<f64>>,
    columns_inverse: Arc<dyn Fft<f64>>,
    column: Vec<Complex<f64>>,
}

impl PlaneTransform {
    fn new(size: [usize; 2]) -> PlaneTransform {
        let mut planner = FftPlannerScalar::<f64>::new();
        PlaneTransform {
            size,
            rows_forward: planner.plan_fft_forward(size[0]),
            columns_forward: planner.plan_fft_forward(size[1]),
            rows_inverse: planner.plan_fft_inverse(size[0]),
            columns_inverse: planner.plan_fft_inverse(size[1]),
            column: vec![Complex::new(0.0, 0.0); size[1]],
        }
    }

    fn transform(&mut self, data: &mut [Complex<f64>], inverse: bool) {
        let [nx, ny] = self.size;
        let (rows, columns) = if inverse {
            (&self.rows_inverse, &self.columns_inverse)
        } else {
            (&self.rows_forward, &self.columns_forward)
        };
        rows.process(data);
        for i in 0..nx {
            for j in 0..ny {
                self.column[j] = data[i + nx * j];
            }
            columns.process(&mut self.column);
            for j in 0..ny {
                data[i + nx * j] = self.column[j];
            }
        }
    }

    /// Add mean_x f(x + r) f(x) for every separation r to `sum`.
    fn add_autocorrelation(&mut self, values: &[f64], sum: &mut [f64]) {
        let count = values.len() as f64;
        let mut data: Vec<Complex<f64>> = values.iter().map(|v| Complex::new(*v, 0.0)).collect();
        self.transform(&mut data, false);
        for value in &mut data {
            *value = Complex::new(value.norm_sqr(), 0.0);
        }
        self.transform(&mut data, true);
        for (total, value) in sum.iter_mut().zip(&data) {
            *total += value.re / (count * count);
        }
    }
}

/// C_uu from every record of one z plane.
pub fn compute(planes: &[FieldPlaneRecord]) -> Result<VelocityCorrelation, ReplayError> {
    let first = planes.first().ok_or_else(|| ReplayError::BadData { what: "no field plane samples".into() })?;
    let first = check_plane(first)?;
    let [nx, ny] = first.size;
    let spacing = first.spacing;
    let mut transform = PlaneTransform::new(first.size);
    let mut sum = vec![0.0; nx * ny];
    let mut pairs = vec![0.0; nx * ny];
    for record in planes {
        let plane = check_plane(record)?;
        if plane.size != first.size {
            return Err(ReplayError::BadData {
                what: format!(
                    "/fields/{} at step {}: size {:?} differs from {:?}",
                    record.name, record.step, plane.size, first.size
                ),
            });
        }
        let mask: Vec<f64> = (0..plane.u.len()).map(|index| if plane.is_fluid(index) { 1.0 } else { 0.0 }).collect();
        let masked = |values: &[f64]| values.iter().zip(&mask).map(|(value, m)| value * m).collect::<Vec<f64>>();
        transform.add_autocorrelation(&masked(plane.u), &mut sum);
        transform.add_autocorrelation(&masked(plane.v), &mut sum);
        transform.add_autocorrelation(&mask, &mut pairs);
    }
    // One fluid pair in one frame adds 1/n^2 to `pairs`; less than half of that is FFT round-off
    // at a separation no fluid pair has.
    let least = 0.5 / (nx * ny) as f64 / (nx * ny) as f64;
    let pair_mean: Vec<f64> =
        sum.iter().zip(&pairs).map(|(s, count)| if *count > least { s / count } else { f64::NAN }).collect();
    let zero = pair_mean[0];
    let normalized: Vec<f64> = pair_mean.iter().map(|s| if zero > 0.0 { s / zero } else { f64::NAN }).collect();
    let rings = nx.min(ny) / 2 + 1;
    let mut ring_sum = vec![0.0; rings];
    let mut ring_count = vec![0usize; rings];
    let signed = |index: usize, n: usize| {
        if index < n.div_ceil(2) { index as f64 } else { index as f64 - n as f64 }
    };
    for j in 0..ny {
        for i in 0..nx {
            let (dx, dy) = (signed(i, nx), signed(j, ny));
            let ring = (dx * dx + dy * dy).sqrt().round() as usize;
            let value = normalized[i + nx * j];
            if ring < rings && value.is_finite() {
                ring_sum[ring] += value;
                ring_count[ring] += 1;
            }
        }
    }
    let r = (0..rings).map(|k| k as f64 * spacing).collect();
    let radial = ring_sum.iter().zip(&ring_count).map(|(s, c)| if *c > 0 { s / *c as f64 } else { f64::NAN }).collect();
    let along_x = (0..rings).map(|k| if k <= nx / 2 { normalized[k] } else { f64::NAN }).collect();
    let along_y = (0..rings).map(|k| if k <= ny / 2 { normalized[nx * k] } else { f64::NAN }).collect();
    Ok(VelocityCorrelation { r, radial, along_x, along_y, frames: planes.len() })
}

/// Table `r,c_uu,c_uu_along_x,c_uu_along_y` and C_uu(r).
pub fn output(correlation: &VelocityCorrelation) -> StatOutput {
    let mut table = Table::new(&["r", "c_uu", "c_uu_along_x", "c_uu_along_y"]);
    for (k, r) in correlation.r.iter().enumerate() {
        table.push_numbers(&[*r, correlation.radial[k], correlation.along_x[k], correlation.along_y[k]]);
    }
    let panel = LinePanel {
        title: "Fluid velocity correlation C_uu (Eq. 30, Fig. 6)".into(),
        x_label: "r / a".into(),
        y_label: "C_uu(r)".into(),
        x_log: false,
        y_log: false,
        series: vec![Series {
            label: "C_uu".into(),
            points: correlation.r.iter().zip(&correlation.radial).map(|(r, c)| [*r, *c]).collect(),
            style: SeriesStyle::Line,
        }],
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
