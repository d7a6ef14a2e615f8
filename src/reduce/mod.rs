//! Reductions whose result does not depend on the thread count: the data are cut into
//! fixed-size chunks (independent of the pool), each chunk is reduced left to right, and the
//! chunk results are combined in chunk order. Parallel speed, serial bits.

use std::ops::Range;

use rayon::prelude::*;

use crate::ranks::Ranks;

/// Values per chunk: large enough to amortize the task, small enough to balance.
pub const CHUNK: usize = 1 << 14;

/// `reduce_chunk` of every fixed chunk of `0..count`, in chunk order.
fn per_chunk(count: usize, reduce_chunk: impl Fn(Range<usize>) -> f64 + Sync) -> Vec<f64> {
    (0..count.div_ceil(CHUNK))
        .into_par_iter()
        .map(|chunk| reduce_chunk(chunk * CHUNK..((chunk + 1) * CHUNK).min(count)))
        .collect()
}

/// NaN-propagating maximum, so that a blow-up is never hidden.
fn max_or_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) }
}

/// Sum of `term(i)` over `0..count`, in the fixed chunked order.
pub fn sum_by(count: usize, term: impl Fn(usize) -> f64 + Sync) -> f64 {
    let partial = per_chunk(count, |range| range.fold(0.0, |sum, i| sum + term(i)));
    partial.iter().fold(0.0, |sum, part| sum + part)
}

/// Maximum of `term(i)` over `0..count` (NaN if any term is NaN).
pub fn max_by(count: usize, term: impl Fn(usize) -> f64 + Sync) -> f64 {
    let partial = per_chunk(count, |range| range.fold(f64::NEG_INFINITY, |max, i| max_or_nan(max, term(i))));
    partial.iter().fold(f64::NEG_INFINITY, |max, part| max_or_nan(max, *part))
}

/// Largest |value| of `values`, NaN if any value is NaN: [`max_by`] of `abs`, with the same
/// result, but vectorized. Each chunk keeps [`LANES`] running maxima and NaN flags, a shape
/// the compiler turns into SIMD (`a > m ? a : m` is x86's `maxpd`, which on its own would
/// drop a NaN, hence the flags); order plays no part in a maximum, so the result is the same
/// on any thread count. The per-step health check spends this on 3 values per cell (issue 13:
/// `max_by`'s branchy NaN test per value was 3% of the paper's monolayer run).
pub fn max_abs(values: &[f64]) -> f64 {
    let partial: Vec<f64> = values
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut max = [0.0f64; LANES];
            let mut nan = [false; LANES];
            let lanes = chunk.chunks_exact(LANES);
            let rest = lanes.remainder();
            for group in lanes {
                for lane in 0..LANES {
                    let magnitude = group[lane].abs();
                    max[lane] = if magnitude > max[lane] { magnitude } else { max[lane] };
                    nan[lane] |= magnitude.is_nan();
                }
            }
            let max = rest.iter().fold(max.into_iter().fold(0.0, f64::max), |max, value| max_or_nan(max, value.abs()));
            if nan.contains(&true) { f64::NAN } else { max }
        })
        .collect();
    partial.iter().fold(f64::NEG_INFINITY, |max, part| max_or_nan(max, *part))
}

/// Lanes of [`max_abs`]: two SSE2 or one AVX register of f64, twice over.
const LANES: usize = 8;

/// The maximum of every rank's `value`, combined in rank order (NaN if any is NaN). A maximum
/// is exact, so it equals the maximum over the whole grid on one rank.
pub fn max_across(ranks: Ranks, value: f64) -> f64 {
    ranks.all_gather(value).into_iter().fold(f64::NEG_INFINITY, max_or_nan)
}

/// Plain left-to-right sum of a short sequence (per-particle integrals over collocation points).
pub fn ordered_sum(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(0.0, |sum, value| sum + value)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
    }

    #[test]
    fn max_abs_is_max_by_of_abs_nan_and_all() {
        let mut random = crate::random::SplitMix64(5);
        let mut values: Vec<f64> =
            (0..3 * CHUNK + 77).map(|_| (random.next_u64() as f64 / u64::MAX as f64 - 0.5) * 1e3).collect();
        let reference = |values: &[f64]| max_by(values.len(), |n| values[n].abs());
        values[CHUNK + 5] = -2e3;
        assert_eq!(max_abs(&values).to_bits(), reference(&values).to_bits());
        assert_eq!(max_abs(&values), 2e3);
        for special in [f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE / 4.0, -0.0] {
            let mut with = values.clone();
            with[2 * CHUNK] = special;
            assert_eq!(max_abs(&with).to_bits(), reference(&with).to_bits(), "{special}");
        }
        for nan in [f64::NAN, -f64::NAN] {
            values[3 * CHUNK + 1] = nan;
            assert!(max_abs(&values).is_nan() && reference(&values).is_nan());
        }
        assert_eq!(max_abs(&[-0.0, -0.0]).to_bits(), 0.0f64.to_bits());
        assert_eq!(max_abs(&[]), reference(&[]));
    }

    #[test]
    fn sums_are_bitwise_independent_of_threads() {
        // Terms of wildly different sizes make any change of summation order visible.
        let term = |i: usize| ((i * 2654435761) % 1000) as f64 * 10f64.powi((i % 17) as i32 - 8);
        let count = 5 * CHUNK + 123;
        let one = on_threads(1, || sum_by(count, term));
        let two = on_threads(2, || sum_by(count, term));
        assert_eq!(one.to_bits(), two.to_bits());
        let serial_chunks = (0..count.div_ceil(CHUNK))
            .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(count)).fold(0.0, |s, i| s + term(i)))
            .fold(0.0, |s, p| s + p);
        assert_eq!(one.to_bits(), serial_chunks.to_bits());
    }

    #[test]
    fn max_propagates_nan() {
        assert_eq!(max_by(10, |i| i as f64), 9.0);
        assert!(max_by(3 * CHUNK, |i| if i == 2 * CHUNK + 5 { f64::NAN } else { 1.0 }).is_nan());
    }
}
