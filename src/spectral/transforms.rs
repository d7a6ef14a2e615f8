//! The data movement of the spectral solvers: real FFTs along x (two real rows per complex FFT)
//! and complex FFTs along y, plane by plane, into a spectrum kept in plane order; and the z stage,
//! which gathers blocks of consecutive z-lines of every plane into contiguous lines, works on
//! them and scatters them back.
//!
//! Over ranks (z slabs, `grid::decomposition`), the x/y transforms work on a rank's own planes,
//! and the z stage on its own z-lines: whole blocks of `LINES_PER_BLOCK` lines, the blocks split
//! over the ranks as evenly as they go. [`Transforms::planes_to_lines`] and [`Transforms::lines_to_planes`]
//! are the global transposes between the two (one all-to-all each); on one rank they hand the
//! same storage over without copying. Every line is transformed and solved by the same kernel
//! with the same arithmetic whichever rank and block hold it, so results do not depend on the
//! rank count.

use rayon::prelude::*;
use rustfft::FftDirection;
use rustfft::num_complex::Complex64;

use super::line_fft::{FftKernel, LineFft, gather, scatter};
use super::{difference_multiplier, periodic_eigenvalue};
use crate::grid::{Field, Grid, Slabs};

/// z-lines per block of the z stage (also the batch of one z-FFT call). Per thread the blocks
/// of the four unknowns of the projection take 4 x 64 lines x 257 planes x 16 bytes = 1 MB at
/// 256^3, inside a core's 2 MB L2; each plane contributes 1 kB of contiguous memory per block.
const LINES_PER_BLOCK: usize = 64;

/// Forward and inverse plans of one length.
type FftPair = (LineFft, LineFft);

/// The x and y transforms of a grid, the z transforms when z is periodic, and the Fourier
/// multipliers of the MAC difference operators along the transformed axes.
pub(super) struct Transforms {
    pub nx: usize,
    pub ny: usize,
    pub half_x: usize,
    fft_x_forward: LineFft,
    fft_x_inverse: LineFft,
    fft_y_forward: LineFft,
    fft_y_inverse: LineFft,
    /// Forward and inverse z transforms (periodic z only).
    pub fft_z: Option<FftPair>,
    /// Second-difference eigenvalues along x (q < half_x) and y.
    pub eigen_x: Vec<f64>,
    pub eigen_y: Vec<f64>,
    /// Multipliers of the forward differences (f[i+1] - f[i])/dx along x, y and (periodic) z.
    pub difference_x: Vec<Complex64>,
    pub difference_y: Vec<Complex64>,
    pub difference_z: Vec<Complex64>,
    /// The planes of each rank.
    slabs: Slabs,
}

impl Transforms {
    pub fn new(grid: &Grid, kernel: FftKernel) -> Self {
        let [nx, ny, nz] = grid.cells;
        let dx = grid.spacing;
        let half_x = nx / 2 + 1;
        let periodic_z = grid.z_periodic();
        Self {
            nx,
            ny,
            half_x,
            fft_x_forward: LineFft::new(nx, FftDirection::Forward, kernel),
            fft_x_inverse: LineFft::new(nx, FftDirection::Inverse, kernel),
            fft_y_forward: LineFft::new(ny, FftDirection::Forward, kernel),
            fft_y_inverse: LineFft::new(ny, FftDirection::Inverse, kernel),
            fft_z: periodic_z.then(|| {
                (LineFft::new(nz, FftDirection::Forward, kernel), LineFft::new(nz, FftDirection::Inverse, kernel))
            }),
            eigen_x: (0..half_x).map(|q| periodic_eigenvalue(q, nx, dx)).collect(),
            eigen_y: (0..ny).map(|q| periodic_eigenvalue(q, ny, dx)).collect(),
            difference_x: (0..half_x).map(|q| difference_multiplier(q, nx, dx)).collect(),
            difference_y: (0..ny).map(|q| difference_multiplier(q, ny, dx)).collect(),
            difference_z: if periodic_z {
                (0..nz).map(|q| difference_multiplier(q, nz, dx)).collect()
            } else {
                Vec::new()
            },
            slabs: grid.slabs,
        }
    }

    /// The z-lines (indices into a plane, `ky + ny * q`) whose z stage `rank` computes: whole
    /// blocks, split evenly.
    fn lines_of(&self, rank: usize) -> std::ops::Range<usize> {
        let lines = self.plane_len();
        let blocks = lines.div_ceil(LINES_PER_BLOCK);
        let size = self.slabs.ranks.size();
        let first_block = |rank: usize| rank * (blocks / size) + rank.min(blocks % size);
        (first_block(rank) * LINES_PER_BLOCK).min(lines)..(first_block(rank + 1) * LINES_PER_BLOCK).min(lines)
    }

    /// The z-lines of this rank, every plane of an unknown of `planes` planes, empty until
    /// [`Self::planes_to_lines`] fills it.
    pub fn line_spectrum(&self, planes: usize) -> LineSpectrum {
        let own = self.lines_of(self.slabs.ranks.rank());
        LineSpectrum { planes, first_line: own.start, lines: own.len(), data: Vec::new() }
    }

    /// The pieces of one transpose between `spectrum` (this rank's planes) and `lines` (this
    /// rank's z-lines): per rank, its z-lines, the f64 values of this rank's planes of them, and
    /// of its planes of this rank's lines.
    fn pieces(&self, spectrum: &Spectrum, lines: &LineSpectrum) -> TransposePieces {
        let ranks = 0..self.slabs.ranks.size();
        let lines_of: Vec<_> = ranks.clone().map(|rank| self.lines_of(rank)).collect();
        let of_own_planes = lines_of.iter().map(|range| 2 * range.len() * spectrum.planes).collect();
        let of_own_lines =
            ranks.map(|rank| 2 * lines.lines * self.slabs.field_planes(rank, lines.planes).len()).collect();
        TransposePieces { lines_of, of_own_planes, of_own_lines }
    }

    /// The global transpose from planes to lines: `lines` receives this rank's z-lines of every
    /// plane from every rank's `spectrum` (one all-to-all; on one rank the storage moves over).
    /// `spectrum` is left as scratch.
    pub fn planes_to_lines(&self, spectrum: &mut Spectrum, lines: &mut LineSpectrum, buffer: &mut Vec<Complex64>) {
        if self.slabs.ranks.size() == 1 {
            std::mem::swap(&mut spectrum.data, &mut lines.data);
            return;
        }
        let pieces = self.pieces(spectrum, lines);
        buffer.clear();
        for range in &pieces.lines_of {
            for plane in spectrum.data.chunks(self.plane_len()) {
                buffer.extend_from_slice(&plane[range.clone()]);
            }
        }
        lines.data.resize(lines.lines * lines.planes, Complex64::default());
        let (send, receive) = (&pieces.of_own_planes, &pieces.of_own_lines);
        self.slabs.ranks.all_to_all(as_reals(buffer), send, as_reals_mut(&mut lines.data), receive);
    }

    /// Storage for `lines` of an unknown the z stage computes rather than reads (phi): on one
    /// rank `spectrum`'s, lent as [`Self::planes_to_lines`] lends it, without its values.
    pub fn lines_for_output(&self, spectrum: &mut Spectrum, lines: &mut LineSpectrum) {
        if self.slabs.ranks.size() == 1 {
            std::mem::swap(&mut spectrum.data, &mut lines.data);
        } else {
            lines.data.resize(lines.lines * lines.planes, Complex64::default());
        }
    }

    /// The inverse of [`Self::planes_to_lines`]: `spectrum` gets back this rank's planes of every
    /// rank's lines. `lines` is left as scratch.
    pub fn lines_to_planes(&self, lines: &mut LineSpectrum, spectrum: &mut Spectrum, buffer: &mut Vec<Complex64>) {
        if self.slabs.ranks.size() == 1 {
            std::mem::swap(&mut spectrum.data, &mut lines.data);
            return;
        }
        let pieces = self.pieces(spectrum, lines);
        buffer.resize(self.plane_len() * spectrum.planes, Complex64::default());
        let (send, receive) = (&pieces.of_own_lines, &pieces.of_own_planes);
        self.slabs.ranks.all_to_all(as_reals(&lines.data), send, as_reals_mut(buffer), receive);
        let mut values = buffer.as_slice();
        for range in &pieces.lines_of {
            for plane in spectrum.data.chunks_mut(self.plane_len()) {
                let (piece, rest) = values.split_at(range.len());
                plane[range.clone()].copy_from_slice(piece);
                values = rest;
            }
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
                fft_x.process(rows, scratch);
                for pair in 0..ny / 2 {
                    let packed = &rows[pair * nx..][..nx];
                    for q in 0..half_x {
                        let z = packed[q];
                        let mirror = packed[(nx - q) % nx].conj();
                        out[2 * pair + ny * q] = (z + mirror) * 0.5;
                        out[2 * pair + 1 + ny * q] = (z - mirror) * Complex64::new(0.0, -0.5);
                    }
                }
                fft_y.process(out, scratch);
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
                    fft_y.process(spectrum, scratch);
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
                    fft_x.process(rows, scratch);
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

    /// The z stage over `spectra` (this rank's lines, each of any number of planes): blocks of up
    /// to `LINES_PER_BLOCK` consecutive z-lines, gathered into contiguous lines (z fastest, one
    /// line after the other) where `read` says so, handed to `work` with the plane index of the
    /// block's first line, and scattered back. Where z is periodic the lines are z-spectra: the
    /// gather transforms them forward and the scatter back (unnormalized). Each line is handled
    /// by one thread with the same arithmetic whatever the block, so the thread count never
    /// changes a bit.
    pub fn for_each_line_block<const N: usize>(
        &self,
        spectra: [&mut LineSpectrum; N],
        read: [bool; N],
        work: impl Fn(usize, [&mut [Complex64]; N]) + Sync,
    ) {
        let (plane_len, first_line) = (spectra[0].lines, spectra[0].first_line);
        if plane_len == 0 {
            return;
        }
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
                for ((pieces, &planes), &read) in pieces.iter().zip(&planes).zip(&read) {
                    let (lines_of, tail) = rest.split_at_mut(planes * lines);
                    match (&self.fft_z, read) {
                        (_, false) => {}
                        (Some((forward, _)), true) => forward.gather(pieces, lines_of, scratch),
                        (None, true) => gather(pieces, lines_of),
                    }
                    gathered.push(lines_of);
                    rest = tail;
                }
                let mut gathered: [&mut [Complex64]; N] = gathered.try_into().expect("N spectra");
                work(first_line + block * LINES_PER_BLOCK, gathered.each_mut().map(|lines| &mut **lines));
                for (pieces, lines_of) in pieces.iter_mut().zip(gathered) {
                    match &self.fft_z {
                        Some((_, inverse)) => inverse.scatter(lines_of, pieces, scratch),
                        None => scatter(lines_of, pieces),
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

/// Per rank of a transpose: its z-lines, and the values exchanged with it (f64 counts).
struct TransposePieces {
    lines_of: Vec<std::ops::Range<usize>>,
    /// This rank's planes of that rank's lines.
    of_own_planes: Vec<usize>,
    /// That rank's planes of this rank's lines.
    of_own_lines: Vec<usize>,
}

/// This rank's z-lines of one unknown, every plane: `line + lines * plane`, line counted from
/// `first_line`.
pub(super) struct LineSpectrum {
    pub planes: usize,
    first_line: usize,
    lines: usize,
    data: Vec<Complex64>,
}

impl LineSpectrum {
    /// Values held (none on one rank, where the plane-order storage is lent between transposes).
    pub fn len(&self) -> usize {
        self.data.len()
    }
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

/// The real and imaginary parts of `values`, in order.
fn as_reals(values: &[Complex64]) -> &[f64] {
    // SAFETY: `Complex64` is `#[repr(C)]` with fields `re` and `im` of type f64, so a slice of
    // n of them is 2n f64 of the same alignment.
    unsafe { std::slice::from_raw_parts(values.as_ptr().cast::<f64>(), 2 * values.len()) }
}

pub(super) fn as_reals_mut(values: &mut [Complex64]) -> &mut [f64] {
    // SAFETY: as in `as_reals`; the borrow is exclusive.
    unsafe { std::slice::from_raw_parts_mut(values.as_mut_ptr().cast::<f64>(), 2 * values.len()) }
}

fn scratch_len(ffts: &[&LineFft]) -> usize {
    ffts.iter().map(|fft| fft.scratch_len()).max().unwrap_or(0)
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
