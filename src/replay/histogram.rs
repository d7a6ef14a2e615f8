//! Fixed-range histograms normalized as probability densities, for the PDFs of Figs. 5, 9 and
//! 12 and the |q6|^2 distribution.

/// Equal bins over `[low, high)`; samples outside still count in the total, so the density
/// integrates to the fraction of samples inside the range.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// Lower edge of the first bin.
    pub low: f64,
    /// Upper edge of the last bin.
    pub high: f64,
    /// Samples per bin.
    pub counts: Vec<u64>,
    /// All samples offered, inside the range or not.
    pub total: u64,
}

impl Histogram {
    /// `bins` empty bins over `[low, high)`.
    pub fn new(low: f64, high: f64, bins: usize) -> Histogram {
        Histogram { low, high, counts: vec![0; bins.max(1)], total: 0 }
    }

    /// Bin width.
    pub fn width(&self) -> f64 {
        (self.high - self.low) / self.counts.len() as f64
    }

    /// Count one sample (non-finite samples are ignored); `high` itself falls in the last bin.
    pub fn add(&mut self, value: f64) {
        if !value.is_finite() {
            return;
        }
        self.total += 1;
        if value < self.low || value > self.high {
            return;
        }
        let index = (((value - self.low) / self.width()) as usize).min(self.counts.len() - 1);
        self.counts[index] += 1;
    }

    /// Bin centres.
    pub fn centres(&self) -> Vec<f64> {
        (0..self.counts.len()).map(|k| self.low + (k as f64 + 0.5) * self.width()).collect()
    }

    /// Probability density of each bin: count / (total * width); zero when empty.
    pub fn density(&self) -> Vec<f64> {
        let scale = if self.total > 0 { 1.0 / (self.total as f64 * self.width()) } else { 0.0 };
        self.counts.iter().map(|c| *c as f64 * scale).collect()
    }
}
