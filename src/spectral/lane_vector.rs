//! Four f64 lanes and the operations the batched FFT does on them (add, subtract, multiply,
//! each a single IEEE-754 operation per lane, correctly rounded; never a fused multiply-add), for
//! each instruction set it is compiled for: plain f64 arithmetic (any target), two SSE2 registers
//! (the x86-64 baseline) and one AVX register. Every implementation gives every lane the same
//! bits, so the choice among them is one of speed only.

/// f64 lanes per vector: lines transformed together.
pub(super) const LANES: usize = 4;

// The implementations below spell out four lanes.
const _: () = assert!(LANES == 4);

/// Arithmetic on `LANES` f64 lanes at once.
pub(super) trait LaneVector: Copy {
    fn load(values: &[f64; LANES]) -> Self;
    fn store(self, values: &mut [f64; LANES]);
    fn splat(value: f64) -> Self;
    fn add(self, other: Self) -> Self;
    fn sub(self, other: Self) -> Self;
    fn mul(self, other: Self) -> Self;
}

/// Plain f64 operations, one lane after the other (any target; the compiler may vectorize).
impl LaneVector for [f64; LANES] {
    #[inline(always)]
    fn load(values: &[f64; LANES]) -> Self {
        *values
    }
    #[inline(always)]
    fn store(self, values: &mut [f64; LANES]) {
        *values = self;
    }
    #[inline(always)]
    fn splat(value: f64) -> Self {
        [value; LANES]
    }
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        [self[0] + other[0], self[1] + other[1], self[2] + other[2], self[3] + other[3]]
    }
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        [self[0] - other[0], self[1] - other[1], self[2] - other[2], self[3] - other[3]]
    }
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        [self[0] * other[0], self[1] * other[1], self[2] * other[2], self[3] * other[3]]
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) use x86::{Avx, Sse2};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{LANES, LaneVector};
    use std::arch::x86_64::*;

    /// Two SSE2 registers of two lanes (SSE2 is part of x86-64).
    #[derive(Clone, Copy)]
    pub struct Sse2(__m128d, __m128d);

    impl LaneVector for Sse2 {
        #[inline(always)]
        fn load(values: &[f64; LANES]) -> Self {
            // SAFETY: four f64 in bounds; unaligned loads.
            unsafe { Sse2(_mm_loadu_pd(values.as_ptr()), _mm_loadu_pd(values.as_ptr().add(2))) }
        }
        #[inline(always)]
        fn store(self, values: &mut [f64; LANES]) {
            // SAFETY: four f64 in bounds; unaligned stores.
            unsafe {
                _mm_storeu_pd(values.as_mut_ptr(), self.0);
                _mm_storeu_pd(values.as_mut_ptr().add(2), self.1);
            }
        }
        #[inline(always)]
        fn splat(value: f64) -> Self {
            // SAFETY: SSE2 is part of x86-64.
            unsafe { Sse2(_mm_set1_pd(value), _mm_set1_pd(value)) }
        }
        #[inline(always)]
        fn add(self, other: Self) -> Self {
            // SAFETY: SSE2 is part of x86-64.
            unsafe { Sse2(_mm_add_pd(self.0, other.0), _mm_add_pd(self.1, other.1)) }
        }
        #[inline(always)]
        fn sub(self, other: Self) -> Self {
            // SAFETY: SSE2 is part of x86-64.
            unsafe { Sse2(_mm_sub_pd(self.0, other.0), _mm_sub_pd(self.1, other.1)) }
        }
        #[inline(always)]
        fn mul(self, other: Self) -> Self {
            // SAFETY: SSE2 is part of x86-64.
            unsafe { Sse2(_mm_mul_pd(self.0, other.0), _mm_mul_pd(self.1, other.1)) }
        }
    }

    /// One AVX register of four lanes. Only for code compiled with AVX enabled (the batched
    /// FFT's `#[target_feature(enable = "avx2")]` entry, reached only after run-time detection):
    /// these methods are inlined into it.
    #[derive(Clone, Copy)]
    pub struct Avx(__m256d);

    // SAFETY (every block below): the CPU has AVX, as the only caller's target feature and the
    // detection before it guarantee; loads and stores are of four f64 in bounds, unaligned.
    impl LaneVector for Avx {
        #[inline(always)]
        fn load(values: &[f64; LANES]) -> Self {
            unsafe { Avx(_mm256_loadu_pd(values.as_ptr())) }
        }
        #[inline(always)]
        fn store(self, values: &mut [f64; LANES]) {
            unsafe { _mm256_storeu_pd(values.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn splat(value: f64) -> Self {
            unsafe { Avx(_mm256_set1_pd(value)) }
        }
        #[inline(always)]
        fn add(self, other: Self) -> Self {
            unsafe { Avx(_mm256_add_pd(self.0, other.0)) }
        }
        #[inline(always)]
        fn sub(self, other: Self) -> Self {
            unsafe { Avx(_mm256_sub_pd(self.0, other.0)) }
        }
        #[inline(always)]
        fn mul(self, other: Self) -> Self {
            unsafe { Avx(_mm256_mul_pd(self.0, other.0)) }
        }
    }
}
