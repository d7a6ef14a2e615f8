//! Reductions whose result does not depend on the thread count: the data are cut into
//! fixed-size chunks (independent of the pool), each chunk is summed left to right, and the
//! chunk sums are added in chunk order. Parallel speed, serial bits.

use rayon::prelude::*;

/// Values per chunk: large enough to amortize the task, small enough to balance.
pub const CHUNK: usize = 1 << 14;

/// Sum of `term(i)` over `0..count`, in the fixed chunked order.
pub fn sum_by(count: usize, term: impl Fn(usize) -> f64 + Sync) -> f64 {
    let chunks = count.div_ceil(CHUNK);
    let partial: Vec<f64> = (0..chunks)
        .into_par_iter()
        .map(|chunk| {
            let start = chunk * CHUNK;
            let end = (start + CHUNK).min(count);
            let mut sum = 0.0;
            for i in start..end {
                sum += term(i);
            }
            sum
        })
        .collect();
    partial.iter().fold(0.0, |sum, part| sum + part)
}

/// Maximum of `term(i)` over `0..count` (order-independent, but NaN is propagated so that a
/// blow-up is never hidden).
pub fn max_by(count: usize, term: impl Fn(usize) -> f64 + Sync) -> f64 {
    let chunks = count.div_ceil(CHUNK);
    let partial: Vec<f64> = (0..chunks)
        .into_par_iter()
        .map(|chunk| {
            let start = chunk * CHUNK;
            let end = (start + CHUNK).min(count);
            let mut max = f64::NEG_INFINITY;
            for i in start..end {
                let value = term(i);
                if value.is_nan() {
                    return f64::NAN;
                }
                max = max.max(value);
            }
            max
        })
        .collect();
    partial
        .iter()
        .fold(f64::NEG_INFINITY, |max, part| if part.is_nan() || max.is_nan() { f64::NAN } else { max.max(*part) })
}

/// Plain left-to-right sum of a short slice (per-particle integrals over collocation points).
pub fn ordered_sum(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(0.0, |sum, value| sum + value)
}
