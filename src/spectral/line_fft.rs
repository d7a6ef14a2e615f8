//! The FFTs of the spectral solvers along one axis, for consecutive lines of one length: the
//! batched kernel of `batched_fft` for powers of two (the same bits on every CPU, with SIMD),
//! rustfft's scalar kernels for any other length (`domain.cells` need only be even).

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftDirection};
use std::sync::Arc;

use super::batched_fft::BatchedFft;
use super::transforms::as_reals_mut;
use crate::grid::Planes;

/// Which FFT kernels a solver uses. Both give the same bits on every machine; they differ from
/// each other in the last bits. The fluid step uses the default, the batched kernel: measured
/// 1.15-1.5 times faster than rustfft's scalar kernels on the 3-D FFT pair, and the fluid step
/// 3-26% faster (docs/performance.md); its twiddles come from `libm`, not the platform's sin
/// and cos. rustfft's scalar kernels stay for the benchmark's comparison and the other lengths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FftKernel {
    /// rustfft's scalar kernels for every length.
    RustfftScalar,
    /// `batched_fft` for power-of-two lengths of at least 8, rustfft's scalar kernels otherwise.
    #[default]
    Batched,
}

/// One length's transform in one direction.
pub(super) enum LineFft {
    Batched(BatchedFft),
    Rustfft(Arc<dyn Fft<f64>>),
}

impl LineFft {
    pub fn new(length: usize, direction: FftDirection, kernel: FftKernel) -> Self {
        let inverse = direction == FftDirection::Inverse;
        if kernel == FftKernel::Batched && length >= 8 && length.is_power_of_two() {
            LineFft::Batched(BatchedFft::new(length, inverse))
        } else {
            LineFft::Rustfft(plan(length, direction))
        }
    }

    /// Complex values of scratch that [`Self::process`] needs.
    pub fn scratch_len(&self) -> usize {
        match self {
            LineFft::Batched(fft) => fft.scratch_len().div_ceil(2),
            LineFft::Rustfft(fft) => fft.get_inplace_scratch_len(),
        }
    }

    /// Transforms every line of `lines` (consecutive lines of the plan's length) in place.
    pub fn process(&self, lines: &mut [Complex64], scratch: &mut [Complex64]) {
        match self {
            LineFft::Batched(fft) => fft.process(lines, as_reals_mut(scratch)),
            LineFft::Rustfft(fft) => fft.process_with_scratch(lines, scratch),
        }
    }

    /// Line l of `lines` (the plan's length n from `l n`) becomes the transform of
    /// (`pieces[k][l]`, k < n), for every l < `pieces[k].len()`; the pieces of the planes k that
    /// `planes` leaves out are taken as zero, never read.
    pub fn gather(
        &self,
        pieces: &[&mut [Complex64]],
        planes: Planes,
        lines: &mut [Complex64],
        scratch: &mut [Complex64],
    ) {
        match self {
            LineFft::Batched(fft) => fft.gather(pieces, planes, lines, as_reals_mut(scratch)),
            LineFft::Rustfft(fft) => {
                gather(pieces, planes, lines);
                fft.process_with_scratch(lines, scratch);
            }
        }
    }

    /// `pieces[k][l]` becomes value k of the transform of line l of `lines`, for the planes k of
    /// `planes` (the other pieces are left as they were); `lines` is left as scratch.
    pub fn scatter(
        &self,
        lines: &mut [Complex64],
        pieces: &mut [&mut [Complex64]],
        planes: Planes,
        scratch: &mut [Complex64],
    ) {
        match self {
            LineFft::Batched(fft) => fft.scatter(lines, pieces, planes, as_reals_mut(scratch)),
            LineFft::Rustfft(fft) => {
                fft.process_with_scratch(lines, scratch);
                scatter(lines, pieces, planes);
            }
        }
    }
}

/// Line l of `lines` (`pieces.len()` values from `l pieces.len()`) gets (`pieces[k][l]`, k),
/// zero for the planes k that `planes` leaves out (their pieces are not read).
pub(super) fn gather(pieces: &[&mut [Complex64]], planes: Planes, lines: &mut [Complex64]) {
    let count = pieces.len();
    for (plane, piece) in pieces.iter().enumerate() {
        let included = planes.contains(plane);
        for line in 0..piece.len() {
            lines[plane + count * line] = if included { piece[line] } else { Complex64::default() };
        }
    }
}

/// The converse of [`gather`], for the planes of `planes` (the other pieces are left as they
/// were).
pub(super) fn scatter(lines: &[Complex64], pieces: &mut [&mut [Complex64]], planes: Planes) {
    let count = pieces.len();
    for (plane, piece) in pieces.iter_mut().enumerate().filter(|(plane, _)| planes.contains(*plane)) {
        for (line, value) in piece.iter_mut().enumerate() {
            *value = lines[plane + count * line];
        }
    }
}

/// rustfft's scalar kernels, on every machine. Never the auto-detecting `FftPlanner`, whose AVX
/// and SSE kernels give different bits and are chosen by the CPU at run time (and the SSE ones
/// need SSE4.1, falling back to other kernels without it).
fn plan(length: usize, direction: FftDirection) -> Arc<dyn Fft<f64>> {
    rustfft::FftPlannerScalar::<f64>::new().plan_fft(length, direction)
}
