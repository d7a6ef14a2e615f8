//! A power-of-two complex FFT that transforms a batch of lines at once, with results that do
//! not depend on the CPU.
//!
//! Algorithm: Stockham autosort, decimation in frequency, radix 4 with one radix-2 pass when
//! log2 n is odd (no bit-reversal permutation; two buffers used in turn). At a pass of current
//! length L and stride s (n = L s), for p < L/4 and every q < s,
//! y[q + s(4p + r)] = w^{r p} sum_j (-i)^{r j} x[q + s(p + j L/4)] (r, j = 0..3, w = e^{-2 pi i/L};
//! +i and conj(w) for the inverse), then the next pass on length L/4 and stride 4s.
//!
//! Batch layout: `LANES` lines at a time (zero lanes fill a partial batch), element k of the
//! batch held as `Lanes { re: [f64; LANES], im: [f64; LANES] }`, the lane (the line) fastest:
//! 64 bytes, a cache line. The first pass reads the lines where they are (consecutive lines, or
//! the z stage's runs of consecutive z-lines in every plane: [`BatchedFft::gather`]) and the
//! last writes them back, so there is no separate transpose. Every lane undergoes exactly the
//! same scalar IEEE-754 operations in the same order (adds, subtracts, multiplies by the same
//! twiddle; no fused multiply-add, which Rust never forms on its own), so a line's result is
//! bitwise the same whatever its lane and batch, and whatever instructions carry the lanes
//! (`lane_vector`: plain f64 code on any target, SSE2 on x86-64, AVX in the copy compiled with
//! `avx2` and chosen at run time). The twiddles come from `libm` (a portable implementation,
//! not the platform's libm) below pi/4 and from exact symmetries elsewhere.
//!
//! Unnormalized, like rustfft: forward then inverse multiplies by n.

use rustfft::num_complex::Complex64;

use crate::grid::Planes;

#[cfg(target_arch = "x86_64")]
use super::lane_vector::{Avx, Sse2};
use super::lane_vector::{LANES, LaneVector};

/// Vector instructions the kernel is compiled for. The result is the same for all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Isa {
    /// Plain f64 arithmetic (any target; on x86-64 only the tests' reference).
    #[cfg_attr(all(target_arch = "x86_64", not(test)), expect(dead_code, reason = "x86-64 has SSE2"))]
    Portable,
    /// SSE2, part of every x86-64 CPU.
    #[cfg(target_arch = "x86_64")]
    Sse2,
    /// x86-64 with AVX2, detected at run time.
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

impl Isa {
    /// The widest that this CPU runs.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        return if std::arch::is_x86_feature_detected!("avx2") { Isa::Avx2 } else { Isa::Sse2 };
        #[cfg(not(target_arch = "x86_64"))]
        Isa::Portable
    }
}

/// The plan for one power-of-two length and direction: its twiddle table.
pub(super) struct BatchedFft {
    length: usize,
    inverse: bool,
    /// w^k = (re, im) for k < n, w = e^{-2 pi i/n} (forward) or e^{+2 pi i/n} (inverse).
    twiddles: Vec<(f64, f64)>,
}

/// One value of every line of a batch, `re[lane] + i im[lane]`: 64 bytes, a cache line.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
struct Lanes {
    re: [f64; LANES],
    im: [f64; LANES],
}

/// [`Lanes`] in registers.
#[derive(Clone, Copy)]
struct Complex<V> {
    re: V,
    im: V,
}

impl<V: LaneVector> Complex<V> {
    #[inline(always)]
    fn load(lanes: &Lanes) -> Self {
        Complex { re: V::load(&lanes.re), im: V::load(&lanes.im) }
    }

    #[inline(always)]
    fn store(self, lanes: &mut Lanes) {
        self.re.store(&mut lanes.re);
        self.im.store(&mut lanes.im);
    }

    #[inline(always)]
    fn plus(self, other: Self) -> Self {
        Complex { re: self.re.add(other.re), im: self.im.add(other.im) }
    }

    #[inline(always)]
    fn minus(self, other: Self) -> Self {
        Complex { re: self.re.sub(other.re), im: self.im.sub(other.im) }
    }

    /// self + i other, or self - i other if not `positive`.
    #[inline(always)]
    fn plus_i_times(self, other: Self, positive: bool) -> Self {
        if positive {
            Complex { re: self.re.sub(other.im), im: self.im.add(other.re) }
        } else {
            Complex { re: self.re.add(other.im), im: self.im.sub(other.re) }
        }
    }

    /// (a + ib)(c + id) = (ac - bd) + i(ad + bc).
    #[inline(always)]
    fn times(self, other: Self) -> Self {
        Complex {
            re: self.re.mul(other.re).sub(self.im.mul(other.im)),
            im: self.re.mul(other.im).add(self.im.mul(other.re)),
        }
    }
}

impl BatchedFft {
    /// A plan for `length`, a power of two of at least 8.
    pub fn new(length: usize, inverse: bool) -> Self {
        assert!(length >= 8 && length.is_power_of_two(), "batched FFT length {length}");
        let sign = if inverse { 1.0 } else { -1.0 };
        let twiddles = (0..length)
            .map(|k| {
                let (cos, sin) = unit_root(k, length);
                (cos, sign * sin)
            })
            .collect();
        Self { length, inverse, twiddles }
    }

    /// f64 values of scratch that the transforms need: two buffers of n [`Lanes`].
    pub fn scratch_len(&self) -> usize {
        2 * self.length * 2 * LANES
    }

    /// Transforms every line of `lines` (consecutive lines of the plan's length) in place.
    pub fn process(&self, lines: &mut [Complex64], scratch: &mut [f64]) {
        self.process_on(Isa::detect(), LANES, Job::InPlace(lines), scratch);
    }

    /// Gather and transform in one: line l of `lines` (n values from `l n`) becomes the
    /// transform of (`pieces[k][l]`, k < n), for every l < `pieces[k].len()`, the pieces of the
    /// planes k that `planes` leaves out taken as zero without being read. The z stage's
    /// pieces are the planes' runs of consecutive z-lines; each load of the first pass is then
    /// `LANES` consecutive values of one plane. Same bits as gathering, then [`Self::process`].
    pub fn gather(&self, pieces: &[&mut [Complex64]], planes: Planes, lines: &mut [Complex64], scratch: &mut [f64]) {
        self.process_on(Isa::detect(), LANES, Job::Gather { pieces, planes, lines }, scratch);
    }

    /// The converse of [`Self::gather`]: `pieces[k][l]` becomes value k of the transform of line l
    /// of `lines`, which is left as it was, for the planes k of `planes` (the other pieces are
    /// left as they were).
    pub fn scatter(&self, lines: &[Complex64], pieces: &mut [&mut [Complex64]], planes: Planes, scratch: &mut [f64]) {
        self.process_on(Isa::detect(), LANES, Job::Scatter { lines, pieces, planes }, scratch);
    }

    /// `job` with the given instructions, `lines_per_batch` lines (at most `LANES`) in each
    /// batch, the other lanes zero.
    pub fn process_on(&self, isa: Isa, lines_per_batch: usize, job: Job, scratch: &mut [f64]) {
        assert!((1..=LANES).contains(&lines_per_batch));
        // SAFETY: `Lanes` is 2 LANES f64 (repr(C), no padding) and no stricter aligned than
        // f64, so every bit pattern is valid and the slice is whole `Lanes`.
        let (before, buffers, after) = unsafe { scratch[..self.scratch_len()].align_to_mut::<Lanes>() };
        assert!(before.is_empty() && after.is_empty());
        let buffers = buffers.split_at_mut(self.length);
        match isa {
            Isa::Portable => self.run::<[f64; LANES]>(lines_per_batch, job, buffers),
            #[cfg(target_arch = "x86_64")]
            Isa::Sse2 => self.run::<Sse2>(lines_per_batch, job, buffers),
            // SAFETY: `Isa::Avx2` is only made by `detect` on a CPU with AVX2, or by tests that
            // checked for it.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { self.run_avx2(lines_per_batch, job, buffers) },
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn run_avx2(&self, per_batch: usize, job: Job, buffers: (&mut [Lanes], &mut [Lanes])) {
        self.run::<Avx>(per_batch, job, buffers);
    }

    #[inline(always)]
    fn run<V: LaneVector>(&self, per_batch: usize, job: Job, (first, second): (&mut [Lanes], &mut [Lanes])) {
        let n = self.length;
        let batches = |count: usize| (0..count).step_by(per_batch).map(move |line| (line, per_batch.min(count - line)));
        match job {
            Job::InPlace(lines) => {
                assert!(lines.len().is_multiple_of(n));
                for batch in lines.chunks_mut(n * per_batch) {
                    let width = batch.len() / n;
                    self.transform_batch::<V>(&mut InPlace { lines: batch, width }, first, second);
                }
            }
            Job::Gather { pieces, planes, lines } => {
                assert_eq!(pieces.len(), n);
                let count = pieces[0].len();
                for (line, width) in batches(count) {
                    let lines = &mut lines[line * n..][..width * n];
                    self.transform_batch::<V>(&mut Gather { pieces, planes, line, width, lines }, first, second);
                }
            }
            Job::Scatter { lines, pieces, planes } => {
                assert_eq!(pieces.len(), n);
                let count = pieces[0].len();
                for (line, width) in batches(count) {
                    let lines = &lines[line * n..][..width * n];
                    self.transform_batch::<V>(&mut Scatter { lines, pieces, planes, line, width }, first, second);
                }
            }
        }
    }

    /// One batch: the first pass reads `ends`, the last writes it, the passes between go from
    /// one buffer to the other (n >= 8: two passes or more).
    #[inline(always)]
    fn transform_batch<V: LaneVector>(
        &self,
        ends: &mut (impl Source + Target),
        first: &mut [Lanes],
        second: &mut [Lanes],
    ) {
        let mut pass = Pass::over(self.length, 1);
        self.pass::<V>(pass, &*ends, &mut *first);
        let (mut source, mut target) = (first, second);
        loop {
            pass = Pass::over(pass.length / pass.radix, pass.stride * pass.radix);
            if pass.length == pass.radix {
                return self.pass::<V>(pass, &*source, ends);
            }
            self.pass::<V>(pass, &*source, &mut *target);
            std::mem::swap(&mut source, &mut target);
        }
    }

    #[inline(always)]
    fn pass<V: LaneVector>(&self, pass: Pass, source: &(impl Source + ?Sized), target: &mut (impl Target + ?Sized)) {
        if pass.radix == 2 {
            radix2_pass::<V>(pass.stride, source, target);
        } else {
            self.radix4_pass::<V>(pass, source, target);
        }
    }

    /// One radix-4 pass from `source` to `target`.
    #[inline(always)]
    fn radix4_pass<V: LaneVector>(
        &self,
        Pass { length, stride, .. }: Pass,
        source: &(impl Source + ?Sized),
        target: &mut (impl Target + ?Sized),
    ) {
        let quarter = length / 4;
        for p in 0..quarter {
            let (from, to) = (p * stride, 4 * p * stride);
            if p == 0 {
                radix4_butterflies::<V, false>(
                    [from, quarter * stride, stride],
                    source,
                    target,
                    to,
                    None,
                    self.inverse,
                );
            } else {
                // w^{r p} of this length is w^{r p stride} of the whole.
                let twiddle = |r: usize| {
                    let (re, im) = self.twiddles[r * p * stride];
                    Complex { re: V::splat(re), im: V::splat(im) }
                };
                let twiddles = [twiddle(1), twiddle(2), twiddle(3)];
                radix4_butterflies::<V, true>(
                    [from, quarter * stride, stride],
                    source,
                    target,
                    to,
                    Some(twiddles),
                    self.inverse,
                );
            }
        }
    }
}

/// One Stockham pass: radix, current length, stride.
#[derive(Debug, Clone, Copy)]
struct Pass {
    radix: usize,
    length: usize,
    stride: usize,
}

impl Pass {
    /// Radix 4 while the length allows, then 2.
    fn over(length: usize, stride: usize) -> Self {
        Pass { radix: if length >= 4 { 4 } else { 2 }, length, stride }
    }
}

/// Where a pass reads element k of every lane.
trait Source {
    fn load<V: LaneVector>(&self, k: usize) -> Complex<V>;
}

/// Where a pass writes element k of every lane.
trait Target {
    fn store<V: LaneVector>(&mut self, k: usize, value: Complex<V>);
}

impl Source for [Lanes] {
    #[inline(always)]
    fn load<V: LaneVector>(&self, k: usize) -> Complex<V> {
        Complex::load(&self[k])
    }
}

impl Target for [Lanes] {
    #[inline(always)]
    fn store<V: LaneVector>(&mut self, k: usize, value: Complex<V>) {
        value.store(&mut self[k]);
    }
}

/// What to transform.
pub(super) enum Job<'a, 'b> {
    /// Consecutive lines, in place.
    InPlace(&'a mut [Complex64]),
    /// See [`BatchedFft::gather`].
    Gather { pieces: &'a [&'b mut [Complex64]], planes: Planes<'a>, lines: &'a mut [Complex64] },
    /// See [`BatchedFft::scatter`].
    Scatter { lines: &'a [Complex64], pieces: &'a mut [&'b mut [Complex64]], planes: Planes<'a> },
}

/// `width` (<= `LANES`) consecutive lines of n values, read by the first pass and written by
/// the last.
struct InPlace<'a> {
    lines: &'a mut [Complex64],
    width: usize,
}

/// Lines `line..line + width` of the pieces of `planes` (the others zero), read by the first
/// pass; the lines written by the last.
struct Gather<'a, 'b> {
    pieces: &'a [&'b mut [Complex64]],
    planes: Planes<'a>,
    line: usize,
    width: usize,
    lines: &'a mut [Complex64],
}

/// `width` lines, read by the first pass; lines `line..line + width` of the pieces of
/// `planes`, written by the last.
struct Scatter<'a, 'b> {
    lines: &'a [Complex64],
    pieces: &'a mut [&'b mut [Complex64]],
    planes: Planes<'a>,
    line: usize,
    width: usize,
}

/// Lanes `0..width` from `value(lane)`, the others zero.
#[inline(always)]
fn load_lanes<V: LaneVector>(width: usize, value: impl Fn(usize) -> Complex64) -> Complex<V> {
    let (mut re, mut im) = ([0.0; LANES], [0.0; LANES]);
    if width == LANES {
        for lane in 0..LANES {
            (re[lane], im[lane]) = (value(lane).re, value(lane).im);
        }
    } else {
        for lane in 0..width {
            (re[lane], im[lane]) = (value(lane).re, value(lane).im);
        }
    }
    Complex { re: V::load(&re), im: V::load(&im) }
}

/// Lanes `0..width` of `value` handed to `store(lane, value)`.
#[inline(always)]
fn store_lanes<V: LaneVector>(width: usize, value: Complex<V>, mut store: impl FnMut(usize, Complex64)) {
    let (mut re, mut im) = ([0.0; LANES], [0.0; LANES]);
    value.re.store(&mut re);
    value.im.store(&mut im);
    if width == LANES {
        for lane in 0..LANES {
            store(lane, Complex64::new(re[lane], im[lane]));
        }
    } else {
        for lane in 0..width {
            store(lane, Complex64::new(re[lane], im[lane]));
        }
    }
}

impl Source for InPlace<'_> {
    #[inline(always)]
    fn load<V: LaneVector>(&self, k: usize) -> Complex<V> {
        let n = self.lines.len() / self.width;
        load_lanes(self.width, |lane| self.lines[lane * n + k])
    }
}

impl Target for InPlace<'_> {
    #[inline(always)]
    fn store<V: LaneVector>(&mut self, k: usize, value: Complex<V>) {
        let n = self.lines.len() / self.width;
        store_lanes(self.width, value, |lane, value| self.lines[lane * n + k] = value);
    }
}

impl Source for Gather<'_, '_> {
    #[inline(always)]
    fn load<V: LaneVector>(&self, k: usize) -> Complex<V> {
        if !self.planes.contains(k) {
            return Complex { re: V::splat(0.0), im: V::splat(0.0) };
        }
        let run = &self.pieces[k][self.line..][..self.width];
        load_lanes(self.width, |lane| run[lane])
    }
}

impl Target for Gather<'_, '_> {
    #[inline(always)]
    fn store<V: LaneVector>(&mut self, k: usize, value: Complex<V>) {
        let n = self.pieces.len();
        store_lanes(self.width, value, |lane, value| self.lines[lane * n + k] = value);
    }
}

impl Source for Scatter<'_, '_> {
    #[inline(always)]
    fn load<V: LaneVector>(&self, k: usize) -> Complex<V> {
        let n = self.pieces.len();
        load_lanes(self.width, |lane| self.lines[lane * n + k])
    }
}

impl Target for Scatter<'_, '_> {
    #[inline(always)]
    fn store<V: LaneVector>(&mut self, k: usize, value: Complex<V>) {
        if !self.planes.contains(k) {
            return;
        }
        let run = &mut self.pieces[k][self.line..][..self.width];
        store_lanes(self.width, value, |lane, value| run[lane] = value);
    }
}

/// For q < stride: `target[to + q + r stride]` = w_r times the 4-point DFT (exponent sign + if
/// `inverse`) of `source[from + q + j quarter]`, j = 0..3; w_0 = 1 and w_1..3 = `twiddles` if
/// `TWIDDLED`. `[from, quarter, stride]` are in elements.
#[inline(always)]
fn radix4_butterflies<V: LaneVector, const TWIDDLED: bool>(
    [from, quarter, stride]: [usize; 3],
    source: &(impl Source + ?Sized),
    target: &mut (impl Target + ?Sized),
    to: usize,
    twiddles: Option<[Complex<V>; 3]>,
    inverse: bool,
) {
    for q in 0..stride {
        let a = source.load::<V>(from + q);
        let b = source.load::<V>(from + q + quarter);
        let c = source.load::<V>(from + q + 2 * quarter);
        let d = source.load::<V>(from + q + 3 * quarter);
        let (sum_ac, difference_ac) = (a.plus(c), a.minus(c));
        let (sum_bd, difference_bd) = (b.plus(d), b.minus(d));
        let mut first = difference_ac.plus_i_times(difference_bd, inverse);
        let mut even = sum_ac.minus(sum_bd);
        let mut last = difference_ac.plus_i_times(difference_bd, !inverse);
        if TWIDDLED && let Some([w1, w2, w3]) = twiddles {
            (first, even, last) = (first.times(w1), even.times(w2), last.times(w3));
        }
        let at = to + q;
        target.store(at, sum_ac.plus(sum_bd));
        target.store(at + stride, first);
        target.store(at + 2 * stride, even);
        target.store(at + 3 * stride, last);
    }
}

/// The last pass of an odd power of two: length 2, twiddles 1.
#[inline(always)]
fn radix2_pass<V: LaneVector>(stride: usize, source: &(impl Source + ?Sized), target: &mut (impl Target + ?Sized)) {
    for q in 0..stride {
        let (a, b) = (source.load::<V>(q), source.load::<V>(q + stride));
        target.store(q, a.plus(b));
        target.store(q + stride, a.minus(b));
    }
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

    const LENGTHS: [usize; 7] = [8, 16, 32, 64, 128, 256, 512];

    /// `count` lines of `n` seeded values in [-1, 1)^2.
    fn random_lines(n: usize, count: usize, seed: u64) -> Vec<Complex64> {
        let mut random = SplitMix64(seed);
        (0..n * count).map(|_| Complex64::new(2.0 * random.uniform() - 1.0, 2.0 * random.uniform() - 1.0)).collect()
    }

    fn transform(lines: &[Complex64], n: usize, inverse: bool, isa: Isa, lanes: usize) -> Vec<Complex64> {
        let fft = BatchedFft::new(n, inverse);
        let mut scratch = vec![0.0; fft.scratch_len()];
        let mut out = lines.to_vec();
        fft.process_on(isa, lanes, Job::InPlace(&mut out), &mut scratch);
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

    fn same_bits(a: &[Complex64], b: &[Complex64]) -> bool {
        a.len() == b.len()
            && a.iter().zip(b).all(|(a, b)| a.re.to_bits() == b.re.to_bits() && a.im.to_bits() == b.im.to_bits())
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
        #[cfg(not(target_arch = "x86_64"))]
        let isas = vec![Isa::Portable];
        #[cfg(target_arch = "x86_64")]
        let mut isas = vec![Isa::Portable, Isa::Sse2];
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
                let one_at_a_time = transform(&lines, n, inverse, Isa::Portable, 1);
                for &isa in &isas {
                    for lanes in [1, 2, 4] {
                        let batched = transform(&lines, n, inverse, isa, lanes);
                        assert!(
                            same_bits(&batched, &one_at_a_time),
                            "n {n} inverse {inverse} {isa:?} width {lanes}: bits differ"
                        );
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

    #[test]
    fn gather_and_scatter_are_the_transform_of_the_gathered_lines_to_the_bit() {
        for n in LENGTHS {
            // 13 lines: three batches of four and one of a single line.
            let count = 13;
            let planes = random_lines(count, n, 3 * n as u64);
            let mut pieces: Vec<Vec<Complex64>> = planes.chunks(count).map(<[Complex64]>::to_vec).collect();
            let gathered: Vec<Complex64> = (0..count * n).map(|index| pieces[index % n][index / n]).collect();
            for inverse in [false, true] {
                let fft = BatchedFft::new(n, inverse);
                let mut scratch = vec![0.0; fft.scratch_len()];
                let expected = transform(&gathered, n, inverse, Isa::Portable, 1);
                let mut views: Vec<&mut [Complex64]> = pieces.iter_mut().map(Vec::as_mut_slice).collect();
                let mut lines = vec![Complex64::default(); count * n];
                fft.gather(&views, Planes::All, &mut lines, &mut scratch);
                assert!(same_bits(&lines, &expected), "n {n} inverse {inverse}: gather");
                let before = lines.clone();
                fft.scatter(&lines, &mut views, Planes::All, &mut scratch);
                let scattered: Vec<Complex64> = (0..count * n).map(|index| views[index % n][index / n]).collect();
                let expected = transform(&before, n, inverse, Isa::Portable, 1);
                assert!(same_bits(&scattered, &expected), "n {n} inverse {inverse}: scatter");
                // Put the planes back for the next direction.
                for (index, value) in gathered.iter().enumerate() {
                    views[index % n][index / n] = *value;
                }
            }
        }
    }

    /// A gather over some planes is the transform of lines that are zero on the others, which it
    /// never reads (here NaN); a scatter over some planes writes those and no other.
    #[test]
    fn gather_and_scatter_over_some_planes_leave_the_others_alone() {
        for n in LENGTHS {
            let count = 6;
            let mask: Vec<bool> = (0..n).map(|plane| plane % 3 == 1).collect();
            let planes = random_lines(count, n, 5 * n as u64);
            let marked = |index: usize| mask[index % n];
            let zeroed: Vec<Complex64> = (0..count * n)
                .map(|index| if marked(index) { planes[(index % n) * count + index / n] } else { Complex64::default() })
                .collect();
            let mut pieces: Vec<Vec<Complex64>> = planes.chunks(count).map(<[Complex64]>::to_vec).collect();
            for (plane, piece) in pieces.iter_mut().enumerate() {
                if !mask[plane] {
                    piece.fill(Complex64::new(f64::NAN, f64::NAN));
                }
            }
            let fft = BatchedFft::new(n, false);
            let mut scratch = vec![0.0; fft.scratch_len()];
            let mut views: Vec<&mut [Complex64]> = pieces.iter_mut().map(Vec::as_mut_slice).collect();
            let mut lines = vec![Complex64::default(); count * n];
            fft.gather(&views, Planes::Marked(&mask), &mut lines, &mut scratch);
            let expected = transform(&zeroed, n, false, Isa::Portable, 1);
            assert!(same_bits(&lines, &expected), "n {n}: gather over some planes");
            fft.scatter(&lines, &mut views, Planes::Unmarked(&mask), &mut scratch);
            let expected = transform(&lines, n, false, Isa::Portable, 1);
            for index in 0..count * n {
                let value = views[index % n][index / n];
                if marked(index) {
                    assert!(same_bits(&[value], &[planes[(index % n) * count + index / n]]), "n {n}: plane written");
                } else {
                    assert!(same_bits(&[value], &[expected[index]]), "n {n}: plane not written");
                }
            }
        }
    }
}
