//! A power-of-two complex FFT that transforms a batch of lines at once, with results that do
//! not depend on the CPU.
//!
//! Algorithm: Stockham autosort, decimation in frequency, radix 4 with one radix-2 pass when
//! log2 n is odd (no bit-reversal permutation; two buffers used in turn). At a pass of current
//! length L and stride s (n = L s), for p < L/4 and every q < s,
//! y[q + s(4p + r)] = w^{r p} sum_j (-i)^{r j} x[q + s(p + j L/4)] (r, j = 0..3, w = e^{-2 pi i/L};
//! +i and conj(w) for the inverse), then the next pass on length L/4 and stride 4s.
//!
//! Batch layout: up to `LANES` lines are copied into split real and imaginary arrays with the
//! lane (the line) fastest, `re[k * width + lane]`. Every lane then undergoes exactly the same
//! scalar IEEE-754 operations in the same order (adds, subtracts, multiplies by the same
//! twiddle; no fused multiply-add, which Rust never forms on its own), so a line's result is
//! bitwise the same whatever the batch width, and whatever vector instructions carry the lanes:
//! the baseline build (SSE2 on x86-64), the AVX2 copy chosen at run time, or plain scalar code
//! on another ISA. The twiddles come from `libm` (a portable implementation, not the platform's
//! libm) on the first octant and exact symmetries elsewhere.
//!
//! Unnormalized, like rustfft: forward then inverse multiplies by n.

use rustfft::num_complex::Complex64;

/// Lines transformed together (the batch width of [`BatchedFft::process`]). Eight f64 lanes are
/// two AVX2 registers, or four SSE2 ones, per array.
const LANES: usize = 8;

/// Vector instructions the kernel is compiled for. The result is the same for all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Isa {
    /// What the target always has (SSE2 on x86-64).
    Baseline,
    /// x86-64 with AVX2, detected at run time.
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

impl Isa {
    /// The widest that this CPU runs.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Isa::Avx2;
        }
        Isa::Baseline
    }
}

/// The plan for one power-of-two length and direction: its twiddle table.
pub(super) struct BatchedFft {
    length: usize,
    inverse: bool,
    /// w^k for k < n, w = e^{-2 pi i/n} (forward) or e^{+2 pi i/n} (inverse).
    twiddle_re: Vec<f64>,
    twiddle_im: Vec<f64>,
}

/// One Stockham pass: current length, stride, lines in the batch.
#[derive(Clone, Copy)]
struct Pass {
    length: usize,
    stride: usize,
    width: usize,
}

impl BatchedFft {
    /// A plan for `length`, a power of two of at least 4.
    pub fn new(length: usize, inverse: bool) -> Self {
        assert!(length >= 4 && length.is_power_of_two(), "batched FFT length {length}");
        let sign = if inverse { 1.0 } else { -1.0 };
        let (twiddle_re, twiddle_im) = (0..length)
            .map(|k| {
                let (cos, sin) = unit_root(k, length);
                (cos, sign * sin)
            })
            .unzip();
        Self { length, inverse, twiddle_re, twiddle_im }
    }

    /// f64 values of scratch that [`Self::process`] needs.
    pub fn scratch_len(&self) -> usize {
        4 * self.length * LANES
    }

    /// Transforms every line of `lines` (consecutive lines of the plan's length) in place.
    pub fn process(&self, lines: &mut [Complex64], scratch: &mut [f64]) {
        self.process_on(Isa::detect(), LANES, lines, scratch);
    }

    /// [`Self::process`] with the given instructions and batch width (at most `LANES`).
    pub fn process_on(&self, isa: Isa, lanes: usize, lines: &mut [Complex64], scratch: &mut [f64]) {
        assert!(lanes <= LANES && lines.len().is_multiple_of(self.length));
        match isa {
            Isa::Baseline => self.process_lines(lanes, lines, scratch),
            // SAFETY: `Isa::Avx2` is only made by `detect` on a CPU with AVX2, or by tests that
            // checked for it.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { self.process_lines_avx2(lanes, lines, scratch) },
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn process_lines_avx2(&self, lanes: usize, lines: &mut [Complex64], scratch: &mut [f64]) {
        self.process_lines(lanes, lines, scratch);
    }

    #[inline(always)]
    fn process_lines(&self, lanes: usize, lines: &mut [Complex64], scratch: &mut [f64]) {
        let n = self.length;
        let (first, second) = scratch[..4 * n * lanes].split_at_mut(2 * n * lanes);
        for batch in lines.chunks_mut(n * lanes) {
            let width = batch.len() / n;
            let size = n * width;
            let (a_re, a_im) = first.split_at_mut(n * lanes);
            let (b_re, b_im) = second.split_at_mut(n * lanes);
            let (mut source, mut target) =
                ([&mut a_re[..size], &mut a_im[..size]], [&mut b_re[..size], &mut b_im[..size]]);
            for (lane, line) in batch.chunks_exact(n).enumerate() {
                for (k, value) in line.iter().enumerate() {
                    source[0][k * width + lane] = value.re;
                    source[1][k * width + lane] = value.im;
                }
            }
            let mut pass = Pass { length: n, stride: 1, width };
            while pass.length >= 2 {
                if pass.length == 2 {
                    radix2_pass(pass, &source, &mut target);
                } else if self.inverse {
                    self.radix4_pass::<true>(pass, &source, &mut target);
                } else {
                    self.radix4_pass::<false>(pass, &source, &mut target);
                }
                std::mem::swap(&mut source, &mut target);
                let radix = pass.length.min(4);
                pass = Pass { length: pass.length / radix, stride: pass.stride * radix, width };
            }
            for (lane, line) in batch.chunks_exact_mut(n).enumerate() {
                for (k, value) in line.iter_mut().enumerate() {
                    *value = Complex64::new(source[0][k * width + lane], source[1][k * width + lane]);
                }
            }
        }
    }

    /// One radix-4 pass from `source` to `target` (real and imaginary arrays).
    #[inline(always)]
    fn radix4_pass<const INVERSE: bool>(&self, pass: Pass, source: &[&mut [f64]; 2], target: &mut [&mut [f64]; 2]) {
        let quarter = pass.length / 4;
        let block = pass.stride * pass.width;
        let [source_re, source_im] = source;
        let [target_re, target_im] = target;
        for p in 0..quarter {
            let [a_re, b_re, c_re, d_re] = [0, 1, 2, 3].map(|j| &source_re[(p + j * quarter) * block..][..block]);
            let [a_im, b_im, c_im, d_im] = [0, 1, 2, 3].map(|j| &source_im[(p + j * quarter) * block..][..block]);
            let (y0_re, rest) = target_re[4 * p * block..][..4 * block].split_at_mut(block);
            let (y1_re, rest) = rest.split_at_mut(block);
            let (y2_re, y3_re) = rest.split_at_mut(block);
            let (y0_im, rest) = target_im[4 * p * block..][..4 * block].split_at_mut(block);
            let (y1_im, rest) = rest.split_at_mut(block);
            let (y2_im, y3_im) = rest.split_at_mut(block);
            let twiddle = |r: usize| (self.twiddle_re[r * p * pass.stride], self.twiddle_im[r * p * pass.stride]);
            let (w1, w2, w3) = (twiddle(1), twiddle(2), twiddle(3));
            for i in 0..block {
                let (apc_re, apc_im) = (a_re[i] + c_re[i], a_im[i] + c_im[i]);
                let (amc_re, amc_im) = (a_re[i] - c_re[i], a_im[i] - c_im[i]);
                let (bpd_re, bpd_im) = (b_re[i] + d_re[i], b_im[i] + d_im[i]);
                let (bmd_re, bmd_im) = (b_re[i] - d_re[i], b_im[i] - d_im[i]);
                // Forward: y1 = amc - i bmd, y3 = amc + i bmd; the inverse swaps the signs of i.
                let (minus_re, minus_im) = (amc_re + bmd_im, amc_im - bmd_re);
                let (plus_re, plus_im) = (amc_re - bmd_im, amc_im + bmd_re);
                let ((t1_re, t1_im), (t3_re, t3_im)) = if INVERSE {
                    ((plus_re, plus_im), (minus_re, minus_im))
                } else {
                    ((minus_re, minus_im), (plus_re, plus_im))
                };
                let (t2_re, t2_im) = (apc_re - bpd_re, apc_im - bpd_im);
                y0_re[i] = apc_re + bpd_re;
                y0_im[i] = apc_im + bpd_im;
                (y1_re[i], y1_im[i]) = multiply((t1_re, t1_im), w1);
                (y2_re[i], y2_im[i]) = multiply((t2_re, t2_im), w2);
                (y3_re[i], y3_im[i]) = multiply((t3_re, t3_im), w3);
            }
        }
    }
}

/// The last pass of an odd power of two: length 2, twiddles 1.
#[inline(always)]
fn radix2_pass(pass: Pass, source: &[&mut [f64]; 2], target: &mut [&mut [f64]; 2]) {
    let block = pass.stride * pass.width;
    for (source, target) in source.iter().zip(target.iter_mut()) {
        let (a, b) = source.split_at(block);
        let (sum, difference) = target.split_at_mut(block);
        for i in 0..block {
            sum[i] = a[i] + b[i];
            difference[i] = a[i] - b[i];
        }
    }
}

/// (a + ib)(c + id), in the one order every lane uses.
#[inline(always)]
fn multiply((a, b): (f64, f64), (c, d): (f64, f64)) -> (f64, f64) {
    (a * c - b * d, a * d + b * c)
}

/// (cos, sin) of 2 pi k/n, n a power of two >= 4: `libm` on angles below pi/4, the correctly
/// rounded 1/sqrt(2) at pi/4, exact reflections and quarter turns beyond, so that the table is
/// symmetric to the bit.
fn unit_root(k: usize, n: usize) -> (f64, f64) {
    let quarter = n / 4;
    let (turns, within) = (k / quarter, k % quarter);
    let angle = |m: usize| std::f64::consts::TAU * m as f64 / n as f64;
    let (cos, sin) = if 2 * within == quarter {
        (std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2)
    } else if 2 * within < quarter {
        (libm::cos(angle(within)), libm::sin(angle(within)))
    } else {
        let complement = angle(quarter - within);
        (libm::sin(complement), libm::cos(complement))
    };
    match turns {
        0 => (cos, sin),
        1 => (-sin, cos),
        2 => (-cos, -sin),
        _ => (sin, -cos),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;
    use rustfft::FftPlanner;

    const LENGTHS: [usize; 8] = [4, 8, 16, 32, 64, 128, 256, 512];

    /// `count` lines of `n` seeded values in [-1, 1)^2.
    fn random_lines(n: usize, count: usize, seed: u64) -> Vec<Complex64> {
        let mut random = SplitMix64(seed);
        (0..n * count).map(|_| Complex64::new(2.0 * random.uniform() - 1.0, 2.0 * random.uniform() - 1.0)).collect()
    }

    fn transform(lines: &[Complex64], n: usize, inverse: bool, isa: Isa, lanes: usize) -> Vec<Complex64> {
        let fft = BatchedFft::new(n, inverse);
        let mut scratch = vec![0.0; fft.scratch_len()];
        let mut out = lines.to_vec();
        fft.process_on(isa, lanes, &mut out, &mut scratch);
        out
    }

    /// The O(n^2) sum X_k = sum_j x_j e^{-+2 pi i jk/n}, each exponent reduced mod n and taken
    /// from f64 `sin`/`cos` of the std library, independently of the kernel's table.
    fn naive_dft(line: &[Complex64], inverse: bool) -> Vec<Complex64> {
        let n = line.len();
        let sign = if inverse { 1.0 } else { -1.0 };
        (0..n)
            .map(|k| {
                line.iter().enumerate().fold(Complex64::default(), |sum, (j, x)| {
                    let angle = std::f64::consts::TAU * ((j * k) % n) as f64 / n as f64;
                    sum + x * Complex64::new(angle.cos(), sign * angle.sin())
                })
            })
            .collect()
    }

    /// max |a - b| / max |b|.
    fn relative_error(a: &[Complex64], b: &[Complex64]) -> f64 {
        let difference = a.iter().zip(b).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
        difference / b.iter().map(|b| b.norm()).fold(0.0, f64::max)
    }

    #[test]
    fn matches_the_naive_dft_to_round_off() {
        for n in LENGTHS {
            for inverse in [false, true] {
                let lines = random_lines(n, 3, n as u64);
                let fast = transform(&lines, n, inverse, Isa::detect(), LANES);
                for (line, fast) in lines.chunks(n).zip(fast.chunks(n)) {
                    let error = relative_error(fast, &naive_dft(line, inverse));
                    let bound = 1e-15 * (n as f64).log2();
                    assert!(error < bound, "n {n} inverse {inverse}: error {error:e} >= {bound:e}");
                }
            }
        }
    }

    #[test]
    fn agrees_with_rustfft_scalar() {
        for n in LENGTHS {
            for inverse in [false, true] {
                let lines = random_lines(n, 5, 7 + n as u64);
                let fast = transform(&lines, n, inverse, Isa::detect(), LANES);
                let direction = if inverse { rustfft::FftDirection::Inverse } else { rustfft::FftDirection::Forward };
                let mut reference = lines.clone();
                rustfft::FftPlannerScalar::new().plan_fft(n, direction).process(&mut reference);
                let error = relative_error(&fast, &reference);
                assert!(error < 1e-15 * (n as f64).log2(), "n {n} inverse {inverse}: {error:e}");
            }
        }
        // The auto-detecting planner as well, on whatever kernels this CPU gets.
        let lines = random_lines(128, 2, 3);
        let mut reference = lines.clone();
        FftPlanner::new().plan_fft_forward(128).process(&mut reference);
        assert!(relative_error(&transform(&lines, 128, false, Isa::detect(), LANES), &reference) < 1e-14);
    }

    #[test]
    fn inverse_undoes_forward() {
        for n in LENGTHS {
            let lines = random_lines(n, 9, 11 + n as u64);
            let spectrum = transform(&lines, n, false, Isa::detect(), LANES);
            let back: Vec<Complex64> =
                transform(&spectrum, n, true, Isa::detect(), LANES).iter().map(|x| x / n as f64).collect();
            let error = relative_error(&back, &lines);
            assert!(error < 1e-15 * (n as f64).log2(), "n {n}: {error:e}");
        }
    }

    #[test]
    fn every_batch_width_and_instruction_set_gives_the_same_bits() {
        let mut isas = vec![Isa::Baseline];
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            isas.push(Isa::Avx2);
        } else {
            eprintln!("no AVX2 on this CPU: only the baseline path is compared");
        }
        for n in LENGTHS {
            for inverse in [false, true] {
                // 13 lines: full batches and a partial one for every width.
                let lines = random_lines(n, 13, 5 * n as u64);
                let one_at_a_time = transform(&lines, n, inverse, Isa::Baseline, 1);
                for &isa in &isas {
                    for lanes in [1, 2, 4, 8] {
                        let batched = transform(&lines, n, inverse, isa, lanes);
                        let same = batched
                            .iter()
                            .zip(&one_at_a_time)
                            .all(|(a, b)| a.re.to_bits() == b.re.to_bits() && a.im.to_bits() == b.im.to_bits());
                        assert!(same, "n {n} inverse {inverse} {isa:?} width {lanes}: bits differ");
                    }
                }
            }
        }
    }

    #[test]
    fn twiddles_are_accurate_and_exactly_symmetric() {
        for n in LENGTHS {
            for k in 0..n {
                let (cos, sin) = unit_root(k, n);
                let angle = std::f64::consts::TAU * k as f64 / n as f64;
                // The reference's own angle is rounded: a few ulps apart at most.
                assert!((cos - angle.cos()).abs() < 1e-15 && (sin - angle.sin()).abs() < 1e-15, "n {n} k {k}");
                let (conj_cos, conj_sin) = unit_root((n - k) % n, n);
                assert!(conj_cos == cos && conj_sin == -sin, "n {n} k {k}: not conjugate symmetric");
                let (turned_cos, turned_sin) = unit_root((k + n / 4) % n, n);
                assert!(turned_cos == -sin && turned_sin == cos, "n {n} k {k}: quarter turn not exact");
            }
        }
    }
}
