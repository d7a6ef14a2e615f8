//! The Cholesky factorization K = L L^T of a point response, by blocks, on every thread, with
//! results that do not depend on the thread count.
//!
//! A body's K is dense, 3 N square (15 000 for a sphere at a/dx 16, 8700 for the paper's
//! circular cylinder), and factorized once at start-up: (3 N)^3 / 3 multiply-adds. The
//! unblocked factorization of nalgebra streams the trailing matrix through memory once per
//! column, on one thread (3-6 G multiply-adds/s here; docs/performance.md). By blocks of
//! `BLOCK` columns (right-looking: factor the diagonal block, solve the blocks below it,
//! subtract their products from the trailing matrix) each block of the trailing matrix is
//! updated from two panels that sit in cache, the blocks in parallel. Every entry is still the
//! same fixed sum, in the same order, whichever thread computes it: L is the same bit for bit
//! on one thread and on many.
//!
//! The matrix is kept as nalgebra stores it (column-major), read as row-major: K is symmetric,
//! so the two are the same, and the factor overwrites the lower triangle in rows (L[i][j],
//! j <= i, at i n + j), no second copy of the matrix.

use std::ops::Range;

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// Columns per block: two panels of 64 x 64 doubles (64 kB) and the block they update stay in
/// a core's L2 cache.
const BLOCK: usize = 64;

/// The lower-triangular factor L of a symmetric positive definite matrix, in rows.
#[derive(Debug, Clone)]
pub struct CholeskyFactor {
    /// L[i][j] (j <= i) at i size + j: column-major, L^T in the upper triangle; the lower
    /// triangle is scratch.
    upper: DMatrix<f64>,
}

impl CholeskyFactor {
    /// Factorize `matrix` (symmetric; its lower triangle is read). None if it is not positive
    /// definite to working precision (a pivot not positive).
    pub fn new(matrix: DMatrix<f64>) -> Option<Self> {
        let size = matrix.nrows();
        assert_eq!(size, matrix.ncols(), "a square matrix");
        let mut rows: Vec<f64> = matrix.data.into();
        for first in (0..size).step_by(BLOCK) {
            let end = (first + BLOCK).min(size);
            factor_diagonal_block(&mut rows, size, first, end)?;
            // The panel below: L[i][first..end] = A[i][first..end] L_dd^-T, row by row.
            let (done, below) = rows.split_at_mut(end * size);
            let diagonal = &done[first * size..];
            below.par_chunks_mut(size).for_each(|row| solve_panel_row(row, diagonal, size, first, end));
            // The trailing matrix: A[i][j] -= L[i][first..end] . L[j][first..end] for
            // end <= j <= i, in tiles of BLOCK x BLOCK entries (a block row per task), so that
            // the two pieces of the panel a tile reads stay in cache. Below, i and j count
            // from `end`: row i of `below`, row i of `panel`.
            let width = end - first;
            let panel: Vec<f64> = below.chunks(size).flat_map(|row| row[first..end].iter().copied()).collect();
            let panel_row = |j: usize| &panel[j * width..][..width];
            below.par_chunks_mut(BLOCK * size).enumerate().for_each(|(block_row, rows_of_block)| {
                let top = block_row * BLOCK;
                for left_block in (0..=top).step_by(BLOCK) {
                    // Two rows at a time against two columns at a time (each entry still its own
                    // dot product, as `dot` sums it): every panel value read serves two entries.
                    for (pair, two_rows) in rows_of_block.chunks_mut(2 * size).enumerate() {
                        let i = top + 2 * pair;
                        let columns = left_block..(left_block + BLOCK).min(i + 1);
                        if two_rows.len() < 2 * size {
                            update_row(two_rows, panel_row(i), columns, end, panel_row);
                            continue;
                        }
                        let (upper_row, lower_row) = two_rows.split_at_mut(size);
                        let (upper_left, lower_left) = (panel_row(i), panel_row(i + 1));
                        let paired_end = columns.start + (columns.len() / 2) * 2;
                        for j in (columns.start..paired_end).step_by(2) {
                            let [a, b, c, d] = dot_2x2(upper_left, lower_left, panel_row(j), panel_row(j + 1));
                            upper_row[end + j] -= a;
                            upper_row[end + j + 1] -= b;
                            lower_row[end + j] -= c;
                            lower_row[end + j + 1] -= d;
                        }
                        update_row(upper_row, upper_left, paired_end..columns.end, end, panel_row);
                        let lower_end = (left_block + BLOCK).min(i + 2);
                        update_row(lower_row, lower_left, paired_end..lower_end, end, panel_row);
                    }
                }
            });
        }
        Some(Self { upper: DMatrix::from_vec(size, size, rows) })
    }

    /// x with K x = b.
    pub fn solve(&self, b: &DVector<f64>) -> DVector<f64> {
        let mut x = b.clone();
        self.solve_in_place(&mut x);
        x
    }

    /// X with K X = B.
    pub fn solve_columns(&self, b: &DMatrix<f64>) -> DMatrix<f64> {
        let mut x = b.clone();
        self.solve_in_place(&mut x);
        x
    }

    /// L y = b, then L^T x = y. Read column-major, the rows of L are the columns of the upper
    /// triangle U = L^T, so these are nalgebra's substitutions with U^T and U, which read the
    /// upper triangle only.
    fn solve_in_place<C: nalgebra::Dim, S: nalgebra::StorageMut<f64, nalgebra::Dyn, C>>(
        &self,
        values: &mut nalgebra::Matrix<f64, nalgebra::Dyn, C, S>,
    ) {
        let forward = self.upper.tr_solve_upper_triangular_mut(values);
        let backward = self.upper.solve_upper_triangular_mut(values);
        debug_assert!(forward && backward, "the factor's diagonal is positive");
    }
}

/// The diagonal block's own factor (unblocked, rows first..end), its earlier columns already
/// subtracted.
fn factor_diagonal_block(rows: &mut [f64], size: usize, first: usize, end: usize) -> Option<()> {
    for i in first..end {
        for j in first..=i {
            let mut value = rows[i * size + j];
            for k in first..j {
                value -= rows[i * size + k] * rows[j * size + k];
            }
            if j == i {
                if value.is_nan() || value <= 0.0 {
                    return None;
                }
                rows[i * size + i] = value.sqrt();
            } else {
                rows[i * size + j] = value / rows[j * size + j];
            }
        }
    }
    Some(())
}

/// One row of the panel below the diagonal block: solve l L_dd^T = a for l, in place.
fn solve_panel_row(row: &mut [f64], diagonal: &[f64], size: usize, first: usize, end: usize) {
    for j in first..end {
        let factor_row = &diagonal[(j - first) * size..];
        let mut value = row[j];
        for k in first..j {
            value -= row[k] * factor_row[k];
        }
        row[j] = value / factor_row[j];
    }
}

/// A[i][j] -= left . L[j][first..end] for the columns j of `columns` of one row (its trailing
/// part starts at column `end`).
fn update_row<'a>(
    row: &mut [f64],
    left: &[f64],
    columns: Range<usize>,
    end: usize,
    panel_row: impl Fn(usize) -> &'a [f64],
) {
    for j in columns {
        row[end + j] -= dot(left, panel_row(j));
    }
}

/// [`dot`] of each of `a0`, `a1` with each of `b0`, `b1` (in that order), the four sums side
/// by side, each with `dot`'s arithmetic.
fn dot_2x2(a0: &[f64], a1: &[f64], b0: &[f64], b1: &[f64]) -> [f64; 4] {
    let mut partial = [[0.0; 4]; 4];
    let quads = a0.len() / 4;
    for k in (0..4 * quads).step_by(4) {
        for lane in 0..4 {
            let (x0, x1, y0, y1) = (a0[k + lane], a1[k + lane], b0[k + lane], b1[k + lane]);
            partial[0][lane] += x0 * y0;
            partial[1][lane] += x0 * y1;
            partial[2][lane] += x1 * y0;
            partial[3][lane] += x1 * y1;
        }
    }
    let pairs = [(a0, b0), (a0, b1), (a1, b0), (a1, b1)];
    std::array::from_fn(|entry| {
        let (a, b) = pairs[entry];
        finish_dot(partial[entry], &a[4 * quads..], &b[4 * quads..])
    })
}

/// The sum of products, in order, with four partial sums (so the compiler can keep them in
/// vector registers); the same arithmetic whichever thread calls it.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut partial = [0.0; 4];
    let quads = a.len() / 4;
    for (x, y) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for lane in 0..4 {
            partial[lane] += x[lane] * y[lane];
        }
    }
    finish_dot(partial, &a[4 * quads..], &b[4 * quads..])
}

/// A dot product from its four partial sums over the whole quadruples, then the products of
/// the tails `a`, `b` (fewer than four), in order: the one ending of [`dot`] and [`dot_2x2`].
fn finish_dot(partial: [f64; 4], a: &[f64], b: &[f64]) -> f64 {
    let mut sum = (partial[0] + partial[1]) + (partial[2] + partial[3]);
    for (x, y) in a.iter().zip(b) {
        sum += x * y;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    /// A symmetric positive definite test matrix: M M^T / n + I, M uniform in [-1, 1).
    fn positive_definite(n: usize, seed: u64) -> DMatrix<f64> {
        let mut random = SplitMix64(seed);
        let m = DMatrix::from_fn(n, n, |_, _| 2.0 * random.uniform() - 1.0);
        &m * m.transpose() / n as f64 + DMatrix::identity(n, n)
    }

    #[test]
    fn the_factor_solves_what_nalgebra_solves() {
        // Sizes below, at and across block boundaries, with block rows of even and odd length.
        for n in [1, 5, 63, 64, 65, 131, 200] {
            let matrix = positive_definite(n, 7 + n as u64);
            let b = DVector::from_fn(n, |i, _| 1.0 + (i as f64 * 0.37).sin());
            let ours = CholeskyFactor::new(matrix.clone()).expect("positive definite").solve(&b);
            let reference = nalgebra::Cholesky::new(matrix.clone()).expect("positive definite").solve(&b);
            let error = (&ours - &reference).norm() / reference.norm();
            assert!(error < 1e-13, "n {n}: relative difference {error:e}");
            let residual = (&matrix * &ours - &b).norm() / b.norm();
            assert!(residual < 1e-13, "n {n}: residual {residual:e}");
        }
    }

    #[test]
    fn columns_are_solved_as_vectors_and_bits_do_not_depend_on_threads() {
        let n = 300;
        let matrix = positive_definite(n, 11);
        let b = DMatrix::from_fn(n, 6, |i, j| ((i * 7 + j * 3) as f64 * 0.11).cos());
        let factor = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| CholeskyFactor::new(matrix.clone()).unwrap())
        };
        let (one, two) = (factor(1), factor(2));
        assert!(one.upper.iter().zip(two.upper.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "threads change L");
        let columns = one.solve_columns(&b);
        for j in 0..6 {
            let column = one.solve(&b.column(j).into_owned());
            assert_eq!(column.as_slice(), columns.column(j).as_slice(), "column {j}");
        }
    }

    #[test]
    fn a_matrix_that_is_not_positive_definite_is_refused() {
        let mut matrix = positive_definite(100, 3);
        matrix[(70, 70)] = -1.0;
        assert!(CholeskyFactor::new(matrix).is_none());
        assert!(CholeskyFactor::new(DMatrix::from_element(3, 3, f64::NAN)).is_none());
    }
}
