//! The data movement of the spectral solvers: real FFTs along x (two real rows per complex FFT)
//! and complex FFTs along y, plane by plane, into a spectrum kept in plane order; and the z stage,
//! which gathers blocks of consecutive z-lines of every plane into contiguous lines, works on
//! them and scatters them back. The gather and scatter are the points a pencil decomposition
//! over ranks would turn into all-to-all exchanges.

use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftDirection};
use std::sync::Arc;

use super::{difference_multiplier, periodic_eigenvalue, plan};
use crate::grid::{Field, Grid};

/// z-lines per block of the z stage (also the batch of one z-FFT call). Per thread the blocks
/// of the four unknowns of the projection take 4 x 64 lines x 257 planes x 16 bytes = 1 MB at
/// 256^3, inside a core's 2 MB L2; each plane contributes 1 kB of contiguous memory per block.
const LINES_PER_BLOCK: usize = 64;

/// Forward and inverse plans of one length.
type FftPair = (Arc<dyn Fft<f64>>, Arc<dyn Fft<f64>>);

/// The x and y transforms of a grid, the z transforms when z is periodic, and the Fourier
/// multipliers of the MAC difference operators along the transformed axes.
pub(super) struct Transforms {
    pub nx: usize,
    pub ny: usize,
    pub half_x: usize,
    fft_x_forward: Arc<dyn Fft<f64>>,
    fft_x_inverse: Arc<dyn Fft<f64>>,
    fft_y_forward: Arc<dyn Fft<f64>>,
    fft_y_inverse: Arc<dyn Fft<f64>>,
    /// Forward and inverse z transforms (periodic z only).
    pub fft_z: Option<FftPair>,
    /// Second-difference eigenvalues along x (q < half_x) and y.
    pub eigen_x: Vec<f64>,
    pub eigen_y: Vec<f64>,
    /// Multipliers of the forward differences (f[i+1] - f[i])/dx along x, y and (periodic) z.
    pub difference_x: Vec<Complex64>,
    pub difference_y: Vec<Complex64>,
    pub difference_z: Vec<Complex64>,
}

impl Transforms {
    pub fn new(grid: &Grid) -> Self {
        let [nx, ny, nz] = grid.cells;
        let dx = grid.spacing;
        let half_x = nx / 2 + 1;
        let periodic_z = grid.z_periodic();
        Self {
            nx,
            ny,
            half_x,
            fft_x_forward: plan(nx, FftDirection::Forward),
            fft_x_inverse: plan(nx, FftDirection::Inverse),
            fft_y_forward: plan(ny, FftDirection::Forward),
            fft_y_inverse: plan(ny, FftDirection::Inverse),
            fft_z: periodic_z.then(|| (plan(nz, FftDirection::Forward), plan(nz, FftDirection::Inverse))),
            eigen_x: (0..half_x).map(|q| periodic_eigenvalue(q, nx, dx)).collect(),
            eigen_y: (0..ny).map(|q| periodic_eigenvalue(q, ny, dx)).collect(),
            difference_x: (0..half_x).map(|q| difference_multiplier(q, nx, dx)).collect(),
            difference_y: (0..ny).map(|q| difference_multiplier(q, ny, dx)).collect(),
            difference_z: if periodic_z {
                (0..nz).map(|q| difference_multiplier(q, nz, dx)).collect()
            } else {
                Vec::new()
            },
        }
    }

    /// Values of one plane of a spectrum.
    pub fn plane_len(&self) -> usize {
        self.half_x * self.ny
    }

    /// The factor that makes forward then inverse transforms the identity: 1/(nx ny), times
    /// 1/nz when z is transformed too.
    pub fn normalization(&self, planes: usize) -> f64 {
        let z = if self.fft_z.is_some() { planes } else { 1 };
        1.0 / (self.nx * self.ny * z) as f64
    }

    /// Wavenumbers (q, ky) of z-line `line` of a plane.
    pub fn wavenumbers(&self, line: usize) -> (usize, usize) {
        (line / self.ny, line % self.ny)
    }

    /// A spectrum of `planes` planes, zero, first touched in parallel (the threads that will
    /// use its pages fault them in).
    pub fn spectrum(&self, planes: usize) -> Spectrum {
        let mut data = Vec::new();
        (0..self.plane_len() * planes).into_par_iter().map(|_| Complex64::default()).collect_into_vec(&mut data);
        Spectrum { planes, data }
    }

    /// x and y transforms of `field` into `spectrum`, plane by plane; each plane of the spectrum
    /// is stored y-line by y-line (`ky + ny * q`). All FFTs of a plane go to rustfft in one
    /// batched call.
    pub fn forward_xy(&self, field: &Field, spectrum: &mut Spectrum) {
        let (nx, ny, half_x) = (self.nx, self.ny, self.half_x);
        let (fft_x, fft_y) = (&self.fft_x_forward, &self.fft_y_forward);
        let plane_len = nx * ny;
        let scratch_len = scratch_len(&[fft_x, fft_y]);
        debug_assert_eq!(field.shape, [nx, ny, spectrum.planes]);
        spectrum.data.par_chunks_mut(half_x * ny).enumerate().for_each(|(plane, out)| {
            with_buffers(plane_len / 2, scratch_len, |rows, scratch| {
                let source = &field.data[plane * plane_len..][..plane_len];
                for pair in 0..ny / 2 {
                    let (row_a, row_b) = (&source[2 * pair * nx..][..nx], &source[(2 * pair + 1) * nx..][..nx]);
                    for (value, (a, b)) in rows[pair * nx..][..nx].iter_mut().zip(row_a.iter().zip(row_b)) {
                        *value = Complex64::new(*a, *b);
                    }
                }
                fft_x.process_with_scratch(rows, scratch);
                for pair in 0..ny / 2 {
                    let packed = &rows[pair * nx..][..nx];
                    for q in 0..half_x {
                        let z = packed[q];
                        let mirror = packed[(nx - q) % nx].conj();
                        out[2 * pair + ny * q] = (z + mirror) * 0.5;
                        out[2 * pair + 1 + ny * q] = (z - mirror) * Complex64::new(0.0, -0.5);
                    }
                }
                fft_y.process_with_scratch(out, scratch);
            })
        });
    }

    /// Inverse of `forward_xy` (without the normalization, which the z stage applies), the
    /// result stored into or added to `field`. The spectrum is left as scratch.
    pub fn inverse_xy(&self, spectrum: &mut Spectrum, field: &mut Field, how: Store) {
        let (nx, ny, half_x) = (self.nx, self.ny, self.half_x);
        let (fft_x, fft_y) = (&self.fft_x_inverse, &self.fft_y_inverse);
        let plane_len = nx * ny;
        let scratch_len = scratch_len(&[fft_x, fft_y]);
        debug_assert_eq!(field.shape, [nx, ny, spectrum.planes]);
        field.data.par_chunks_mut(plane_len).zip(spectrum.data.par_chunks_mut(half_x * ny)).for_each(
            |(target, spectrum)| {
                with_buffers(plane_len / 2, scratch_len, |rows, scratch| {
                    fft_y.process_with_scratch(spectrum, scratch);
                    for pair in 0..ny / 2 {
                        let packed = &mut rows[pair * nx..][..nx];
                        let a = |q: usize| spectrum[2 * pair + ny * q];
                        let b = |q: usize| spectrum[2 * pair + 1 + ny * q];
                        for (q, value) in packed.iter_mut().enumerate() {
                            let (aq, bq) = if q < half_x {
                                (hermitian_real_edge(a(q), q, nx), hermitian_real_edge(b(q), q, nx))
                            } else {
                                (a(nx - q).conj(), b(nx - q).conj())
                            };
                            *value = aq + Complex64::new(-bq.im, bq.re);
                        }
                    }
                    fft_x.process_with_scratch(rows, scratch);
                    for pair in 0..ny / 2 {
                        let packed = &rows[pair * nx..][..nx];
                        let (row_a, rest) = target[2 * pair * nx..].split_at_mut(nx);
                        let row_b = &mut rest[..nx];
                        match how {
                            Store::Overwrite => {
                                for ((a, b), value) in row_a.iter_mut().zip(row_b.iter_mut()).zip(packed) {
                                    *a = value.re;
                                    *b = value.im;
                                }
                            }
                            Store::Add => {
                                for ((a, b), value) in row_a.iter_mut().zip(row_b.iter_mut()).zip(packed) {
                                    *a += value.re;
                                    *b += value.im;
                                }
                            }
                        }
                    }
                })
            },
        );
    }

    /// The z stage over `spectra` (each of any number of planes): blocks of up to
    /// `LINES_PER_BLOCK` consecutive z-lines, gathered into contiguous lines (z fastest, one
    /// line after the other), handed to `work` with the index of the block's first line, and
    /// scattered back. `work` gets an FFT scratch buffer as long as the z transforms need.
    /// Each line is handled by one thread with the same arithmetic whatever the block, so the
    /// thread count never changes a bit.
    pub fn for_each_line_block<const N: usize>(
        &self,
        spectra: [&mut Spectrum; N],
        work: impl Fn(usize, [&mut [Complex64]; N], &mut [Complex64]) + Sync,
    ) {
        let plane_len = self.plane_len();
        let planes = spectra.each_ref().map(|spectrum| spectrum.planes);
        let fft_scratch = self.fft_z.as_ref().map_or(0, |(forward, inverse)| scratch_len(&[forward, inverse]));
        let mut per_spectrum = spectra.map(|spectrum| line_blocks(&mut spectrum.data, plane_len).into_iter());
        let block_count = plane_len.div_ceil(LINES_PER_BLOCK);
        let blocks: Vec<[Vec<&mut [Complex64]>; N]> = (0..block_count)
            .map(|_| per_spectrum.each_mut().map(|blocks| blocks.next().expect("one block per spectrum")))
            .collect();
        blocks.into_par_iter().enumerate().for_each(|(block, mut pieces)| {
            let lines = pieces[0][0].len();
            let total: usize = planes.iter().sum::<usize>() * lines;
            with_buffers(total, fft_scratch, |local, scratch| {
                let mut rest = local;
                let mut gathered: Vec<&mut [Complex64]> = Vec::with_capacity(N);
                for (pieces, &planes) in pieces.iter().zip(&planes) {
                    let (lines_of, tail) = rest.split_at_mut(planes * lines);
                    for (plane, piece) in pieces.iter().enumerate() {
                        for (line, value) in piece.iter().enumerate() {
                            lines_of[plane + planes * line] = *value;
                        }
                    }
                    gathered.push(lines_of);
                    rest = tail;
                }
                let mut gathered: [&mut [Complex64]; N] = gathered.try_into().expect("N spectra");
                work(block * LINES_PER_BLOCK, gathered.each_mut().map(|lines| &mut **lines), scratch);
                for (pieces, (lines_of, &planes)) in pieces.iter_mut().zip(gathered.iter().zip(&planes)) {
                    for (plane, piece) in pieces.iter_mut().enumerate() {
                        for (line, value) in piece.iter_mut().enumerate() {
                            *value = lines_of[plane + planes * line];
                        }
                    }
                }
            })
        });
    }
}

/// One unknown's spectrum in plane order: `ky + ny * (q + half_x * plane)`.
pub(super) struct Spectrum {
    pub planes: usize,
    pub data: Vec<Complex64>,
}

/// Whether an inverse transform replaces its target or adds to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Store {
    Overwrite,
    Add,
}

/// Per block of `LINES_PER_BLOCK` lines, the block's piece of every plane.
fn line_blocks(data: &mut [Complex64], plane_len: usize) -> Vec<Vec<&mut [Complex64]>> {
    let planes = data.len() / plane_len;
    let mut blocks: Vec<Vec<&mut [Complex64]>> =
        (0..plane_len.div_ceil(LINES_PER_BLOCK)).map(|_| Vec::with_capacity(planes)).collect();
    for plane in data.chunks_mut(plane_len) {
        for (block, piece) in blocks.iter_mut().zip(plane.chunks_mut(LINES_PER_BLOCK)) {
            block.push(piece);
        }
    }
    blocks
}

/// The k = 0 and k = n/2 coefficients of a real sequence's spectrum are real; dropping the
/// round-off imaginary part there is what a complex-to-real transform does.
fn hermitian_real_edge(value: Complex64, q: usize, n: usize) -> Complex64 {
    if q == 0 || 2 * q == n { Complex64::new(value.re, 0.0) } else { value }
}

fn scratch_len(ffts: &[&Arc<dyn Fft<f64>>]) -> usize {
    ffts.iter().map(|fft| fft.get_inplace_scratch_len()).max().unwrap_or(0)
}

thread_local! {
    /// Per-thread scratch of the transforms, kept between calls: allocating it per parallel
    /// task made every step page-fault fresh memory.
    static COMPLEX_SCRATCH: std::cell::RefCell<Vec<Complex64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Two complex scratch slices of the given lengths from this thread's buffer. Scratch never
/// carries values between uses (each user overwrites before it reads).
fn with_buffers<R>(first: usize, second: usize, f: impl FnOnce(&mut [Complex64], &mut [Complex64]) -> R) -> R {
    COMPLEX_SCRATCH.with(|cell| {
        let mut buffer = cell.borrow_mut();
        if buffer.len() < first + second {
            buffer.resize(first + second, Complex64::default());
        }
        let (a, b) = buffer[..first + second].split_at_mut(first);
        f(a, b)
    })
}
