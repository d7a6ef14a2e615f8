//! The data movement of the spectral solvers: real FFTs along x (two real rows per complex FFT)
//! and complex FFTs along y, plane by plane, into a spectrum kept in plane order; and the z stage,
//! which gathers blocks of consecutive z-lines of every plane into contiguous lines, works on
//! them and scatters them back.
//!
//! Over ranks (pencils, `grid::decomposition`, P1 layers along z times P2 strips along y), the
//! layouts are those of CaNS and 2DECOMP&FFT: the x transforms work on a rank's own rows and
//! planes (x-pencils); the ranks of a layer then trade x wavenumbers for rows (one all-to-all),
//! so that each holds every y of its share of the x wavenumbers (y-pencils), where the y
//! transforms run; the ranks of a strip then trade planes for z-lines (one all-to-all,
//! [`Transforms::planes_to_lines`] and [`Transforms::lines_to_planes`]), whole blocks of
//! `LINES_PER_BLOCK` lines split over the strip's ranks as evenly as they go (z-pencils), where
//! the z stage runs. The inverse goes back the same way. With P2 = 1 (slabs) the x and y
//! transforms of a plane are one pass, as on one rank; with P1 = 1 the z transposes hand the
//! same storage over without copying. Every line is transformed and solved by the same kernel
//! with the same arithmetic whichever rank, batch and block hold it (`batched_fft`: a line's
//! bits do not depend on its lane or batch), so results do not depend on the rank count or the
//! layout.

use std::ops::Range;

use rayon::prelude::*;
use rustfft::FftDirection;
use rustfft::num_complex::Complex64;

use super::line_fft::{FftKernel, LineFft, gather, scatter};
use super::{difference_multiplier, periodic_eigenvalue};
use crate::grid::decomposition::share;
use crate::grid::{Field, Grid, Pencils, Planes};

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
    /// The rows and planes of each rank.
    pub pencils: Pencils,
}

/// Scratch of the transposes, kept between steps (empty on one rank).
#[derive(Default)]
pub(super) struct TransposeBuffers {
    send: Vec<Complex64>,
    receive: Vec<Complex64>,
}

impl TransposeBuffers {
    /// Values held.
    pub fn capacity(&self) -> usize {
        self.send.capacity() + self.receive.capacity()
    }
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
            pencils: grid.pencils,
        }
    }

    /// The x wavenumbers whose y-lines and z-lines the ranks of `strip` hold.
    fn wavenumbers_of(&self, strip: usize) -> Range<usize> {
        share(self.half_x, self.pencils.layout.along_y, strip)
    }

    /// This rank's x wavenumbers.
    fn own_wavenumbers(&self) -> Range<usize> {
        self.wavenumbers_of(self.pencils.strip())
    }

    /// The z-lines (indices into a plane of the spectrum, `ky + ny * (q - first q)`) whose z
    /// stage the rank of `layer` in this rank's strip computes: whole blocks, split evenly.
    fn lines_of(&self, layer: usize) -> Range<usize> {
        let lines = self.plane_len();
        let blocks = lines.div_ceil(LINES_PER_BLOCK);
        let first_block = share(blocks, self.pencils.layout.along_z, layer);
        (first_block.start * LINES_PER_BLOCK).min(lines)..(first_block.end * LINES_PER_BLOCK).min(lines)
    }

    /// The z-lines whose z stage this rank computes.
    pub fn own_lines(&self) -> Range<usize> {
        self.lines_of(self.pencils.layer())
    }

    /// The z-lines of this rank, every plane of an unknown of `planes` planes, empty until
    /// [`Self::planes_to_lines`] fills it.
    pub fn line_spectrum(&self, planes: usize) -> LineSpectrum {
        let own = self.lines_of(self.pencils.layer());
        LineSpectrum { planes, first_line: own.start, lines: own.len(), data: Vec::new() }
    }

    /// The pieces of one z transpose between `spectrum` (this rank's planes) and `lines` (this
    /// rank's z-lines), among the ranks of this rank's strip: per layer, its rank, its z-lines,
    /// and the f64 values of this rank's planes of its lines and of its planes of this rank's
    /// lines.
    fn pieces(&self, spectrum: &Spectrum, lines: &LineSpectrum) -> TransposePieces {
        let pencils = &self.pencils;
        let layers = 0..pencils.layout.along_z;
        let members = layers.clone().map(|layer| pencils.rank_at(layer, pencils.strip())).collect();
        let lines_of: Vec<_> = layers.clone().map(|layer| self.lines_of(layer)).collect();
        let of_own_planes = lines_of.iter().map(|range| 2 * range.len() * spectrum.planes).collect();
        let of_own_lines = layers.map(|l| 2 * lines.lines * pencils.field_planes(l, lines.planes).len()).collect();
        TransposePieces { members, lines_of, of_own_planes, of_own_lines }
    }

    /// Whether the z transposes move data between ranks (more than one layer).
    fn split_along_z(&self) -> bool {
        self.pencils.layout.along_z > 1
    }

    /// The global transpose from planes to lines: `lines` receives this rank's z-lines of every
    /// plane from every rank of its strip (one all-to-all; with one layer the storage moves
    /// over). `spectrum` is left as scratch.
    pub fn planes_to_lines(&self, spectrum: &mut Spectrum, lines: &mut LineSpectrum, buffers: &mut TransposeBuffers) {
        if !self.split_along_z() {
            std::mem::swap(&mut spectrum.data, &mut lines.data);
            return;
        }
        let pieces = self.pieces(spectrum, lines);
        let buffer = &mut buffers.send;
        buffer.clear();
        for range in &pieces.lines_of {
            for plane in spectrum.data.chunks(self.plane_len()) {
                buffer.extend_from_slice(&plane[range.clone()]);
            }
        }
        lines.data.resize(lines.lines * lines.planes, Complex64::default());
        let (send, receive) = (&pieces.of_own_planes, &pieces.of_own_lines);
        let ranks = self.pencils.ranks;
        ranks.all_to_all_among(&pieces.members, as_reals(buffer), send, as_reals_mut(&mut lines.data), receive);
    }

    /// Storage for `lines` of an unknown the z stage computes rather than reads (phi): with one
    /// layer `spectrum`'s, lent as [`Self::planes_to_lines`] lends it, without its values.
    pub fn lines_for_output(&self, spectrum: &mut Spectrum, lines: &mut LineSpectrum) {
        if self.split_along_z() {
            lines.data.resize(lines.lines * lines.planes, Complex64::default());
        } else {
            std::mem::swap(&mut spectrum.data, &mut lines.data);
        }
    }

    /// Give back to `spectrum` the storage [`Self::lines_for_output`] lent to `lines`, without
    /// transposing its values (for lines that are not wanted; over layers each keeps its own).
    pub fn return_output_lines(&self, lines: &mut LineSpectrum, spectrum: &mut Spectrum) {
        if !self.split_along_z() {
            std::mem::swap(&mut spectrum.data, &mut lines.data);
        }
    }

    /// The inverse of [`Self::planes_to_lines`]: `spectrum` gets back this rank's planes of every
    /// rank's lines. `lines` is left as scratch.
    pub fn lines_to_planes(&self, lines: &mut LineSpectrum, spectrum: &mut Spectrum, buffers: &mut TransposeBuffers) {
        if !self.split_along_z() {
            std::mem::swap(&mut spectrum.data, &mut lines.data);
            return;
        }
        let pieces = self.pieces(spectrum, lines);
        let buffer = &mut buffers.receive;
        buffer.resize(self.plane_len() * spectrum.planes, Complex64::default());
        let (send, receive) = (&pieces.of_own_lines, &pieces.of_own_planes);
        let ranks = self.pencils.ranks;
        ranks.all_to_all_among(&pieces.members, as_reals(&lines.data), send, as_reals_mut(buffer), receive);
        let mut values = buffer.as_slice();
        for range in &pieces.lines_of {
            for plane in spectrum.data.chunks_mut(self.plane_len()) {
                let (piece, rest) = values.split_at(range.len());
                plane[range.clone()].copy_from_slice(piece);
                values = rest;
            }
        }
    }

    /// Values of one plane of a spectrum (this rank's x wavenumbers, every ky).
    pub fn plane_len(&self) -> usize {
        self.own_wavenumbers().len() * self.ny
    }

    /// The factor that makes forward then inverse transforms the identity: 1/(nx ny), times
    /// 1/nz when z is transformed too.
    pub fn normalization(&self, planes: usize) -> f64 {
        let z = if self.fft_z.is_some() { planes } else { 1 };
        1.0 / (self.nx * self.ny * z) as f64
    }

    /// Wavenumbers (q, ky) of z-line `line` of a plane.
    pub fn wavenumbers(&self, line: usize) -> (usize, usize) {
        (self.own_wavenumbers().start + line / self.ny, line % self.ny)
    }

    /// A spectrum of `planes` planes, zero, first touched in parallel (the threads that will
    /// use its pages fault them in).
    pub fn spectrum(&self, planes: usize) -> Spectrum {
        let mut data = Vec::new();
        (0..self.plane_len() * planes).into_par_iter().map(|_| Complex64::default()).collect_into_vec(&mut data);
        Spectrum { planes, data }
    }

    /// This rank's rows (a strip of whole pairs).
    fn rows(&self) -> usize {
        self.pencils.own_rows().len()
    }

    /// The x transforms of one plane of `rows` real rows (`source`) into `out`, stored y-line by
    /// y-line for every x wavenumber (`j + rows * q`): two real rows packed into one complex
    /// line, one batched call.
    fn forward_x(
        &self,
        source: &[f64],
        rows: usize,
        packed: &mut [Complex64],
        out: &mut [Complex64],
        scratch: &mut [Complex64],
    ) {
        let (nx, half_x) = (self.nx, self.half_x);
        for pair in 0..rows / 2 {
            let (row_a, row_b) = (&source[2 * pair * nx..][..nx], &source[(2 * pair + 1) * nx..][..nx]);
            for (value, (a, b)) in packed[pair * nx..][..nx].iter_mut().zip(row_a.iter().zip(row_b)) {
                *value = Complex64::new(*a, *b);
            }
        }
        self.fft_x_forward.process(packed, scratch);
        for pair in 0..rows / 2 {
            let packed = &packed[pair * nx..][..nx];
            for q in 0..half_x {
                let z = packed[q];
                let mirror = packed[(nx - q) % nx].conj();
                out[2 * pair + rows * q] = (z + mirror) * 0.5;
                out[2 * pair + 1 + rows * q] = (z - mirror) * Complex64::new(0.0, -0.5);
            }
        }
    }

    /// The inverse of [`Self::forward_x`] (unnormalized): `spectrum` (`j + rows * q`, every x
    /// wavenumber) into the `rows` real rows of `target`, stored or added.
    fn inverse_x(
        &self,
        spectrum: &[Complex64],
        rows: usize,
        packed: &mut [Complex64],
        target: &mut [f64],
        how: Store,
        scratch: &mut [Complex64],
    ) {
        let (nx, half_x) = (self.nx, self.half_x);
        for pair in 0..rows / 2 {
            let packed = &mut packed[pair * nx..][..nx];
            let a = |q: usize| spectrum[2 * pair + rows * q];
            let b = |q: usize| spectrum[2 * pair + 1 + rows * q];
            for (q, value) in packed.iter_mut().enumerate() {
                let (aq, bq) = if q < half_x {
                    (hermitian_real_edge(a(q), q, nx), hermitian_real_edge(b(q), q, nx))
                } else {
                    (a(nx - q).conj(), b(nx - q).conj())
                };
                *value = aq + Complex64::new(-bq.im, bq.re);
            }
        }
        self.fft_x_inverse.process(packed, scratch);
        for pair in 0..rows / 2 {
            let packed = &packed[pair * nx..][..nx];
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
    }

    /// The pieces of one y transpose among the ranks of this rank's layer, strip by strip: its
    /// x wavenumbers, its rows, and the complex values per plane that this rank sends it (`x`
    /// side: its wavenumbers of this rank's rows) and receives from it (`y` side: this rank's
    /// wavenumbers of its rows).
    fn strips(&self) -> Vec<Strip> {
        let (rows, own_wavenumbers) = (self.rows(), self.own_wavenumbers().len());
        (0..self.pencils.layout.along_y)
            .map(|strip| {
                let (wavenumbers, strip_rows) = (self.wavenumbers_of(strip), self.pencils.strip_rows(strip));
                let rank = self.pencils.rank_at(self.pencils.layer(), strip);
                let (x_side, y_side) = (wavenumbers.len() * rows, own_wavenumbers * strip_rows.len());
                Strip { rank, wavenumbers, rows: strip_rows, x_side, y_side }
            })
            .collect()
    }

    /// One y transpose among the ranks of this rank's layer: `buffers.send` holds, strip by
    /// strip, `planes` pieces of `sent[strip]` values; `buffers.receive` gets the strips' pieces
    /// for this rank, `planes` of `received[strip]` values each, in the same order.
    fn trade_within_layer(
        &self,
        strips: &[Strip],
        planes: usize,
        sent: &[usize],
        received: &[usize],
        buffers: &mut TransposeBuffers,
    ) {
        buffers.receive.resize(planes * received.iter().sum::<usize>(), Complex64::default());
        let members: Vec<usize> = strips.iter().map(|strip| strip.rank).collect();
        let reals = |sides: &[usize]| sides.iter().map(|side| 2 * planes * side).collect::<Vec<_>>();
        let (send, receive) = (reals(sent), reals(received));
        let (outgoing, incoming) = (as_reals(&buffers.send), as_reals_mut(&mut buffers.receive));
        self.pencils.ranks.all_to_all_among(&members, outgoing, &send, incoming, &receive);
    }

    /// x and y transforms of `field` into `spectrum`, plane by plane; each plane of the spectrum
    /// is stored y-line by y-line (`ky + ny * (q - first q)`), this rank's x wavenumbers. Only the
    /// planes of `planes` are read (the same on every rank of a layer, which must pass the same
    /// planes): the spectra of the others are left as they were, for the z stage to take as
    /// zero or to keep ([`Self::for_each_line_block`]'s planes). With
    /// every row on this rank (one rank, slabs) both happen in one pass per plane; otherwise the
    /// x transforms of this rank's rows go to the ranks of its layer by x wavenumber (one
    /// all-to-all) before the y transforms.
    pub fn forward_xy(&self, field: &Field, planes: Planes, spectrum: &mut Spectrum, buffers: &mut TransposeBuffers) {
        let (nx, ny, half_x, rows) = (self.nx, self.ny, self.half_x, self.rows());
        let plane_len = nx * rows;
        let scratch_len = scratch_len(&[&self.fft_x_forward, &self.fft_y_forward]);
        debug_assert_eq!(field.shape, [nx, rows, spectrum.planes]);
        let source = |plane: usize| &field.data[plane * plane_len..][..plane_len];
        if self.pencils.layout.along_y == 1 {
            spectrum.data.par_chunks_mut(half_x * ny).enumerate().for_each(|(plane, out)| {
                if !planes.contains(plane) {
                    return;
                }
                with_buffers(plane_len / 2, scratch_len, |packed, scratch| {
                    self.forward_x(source(plane), rows, packed, out, scratch);
                    self.fft_y_forward.process(out, scratch);
                })
            });
            return;
        }
        let strips = self.strips();
        let (selected, planes) = (planes, spectrum.planes);
        let x_sides: Vec<usize> = strips.iter().map(|strip| strip.x_side).collect();
        buffers.send.resize(planes * x_sides.iter().sum::<usize>(), Complex64::default());
        pieces_per_plane(&mut buffers.send, planes, &x_sides).into_par_iter().enumerate().for_each(
            |(plane, mut pieces)| {
                if !selected.contains(plane) {
                    pieces.iter_mut().for_each(|piece| piece.fill(Complex64::default()));
                    return;
                }
                with_buffers(plane_len / 2 + half_x * rows, scratch_len, |buffer, scratch| {
                    let (packed, out) = buffer.split_at_mut(plane_len / 2);
                    self.forward_x(source(plane), rows, packed, out, scratch);
                    for (piece, strip) in pieces.iter_mut().zip(&strips) {
                        piece.copy_from_slice(&out[strip.wavenumbers.start * rows..strip.wavenumbers.end * rows]);
                    }
                })
            },
        );
        let y_sides: Vec<usize> = strips.iter().map(|strip| strip.y_side).collect();
        self.trade_within_layer(&strips, planes, &x_sides, &y_sides, buffers);
        let received = &buffers.receive;
        let wavenumbers = self.own_wavenumbers().len();
        spectrum.data.par_chunks_mut(wavenumbers * ny).enumerate().for_each(|(plane, out)| {
            if !selected.contains(plane) {
                return;
            }
            for (strip, start) in strips.iter().zip(piece_starts(planes, &y_sides, plane)) {
                let (length, piece) = (strip.rows.len(), &received[start..][..strip.y_side]);
                for (line, values) in out.chunks_exact_mut(ny).zip(piece.chunks_exact(length)) {
                    line[strip.rows.clone()].copy_from_slice(values);
                }
            }
            with_buffers(0, scratch_len, |_, scratch| self.fft_y_forward.process(out, scratch));
        });
    }

    /// Inverse of `forward_xy` (without the normalization, which the z stage applies), the
    /// result stored into or added to the planes of `field` that `planes` selects (the others
    /// are left as they are; every rank of a layer must pass the same planes). The spectrum is
    /// left as scratch.
    pub fn inverse_xy(
        &self,
        spectrum: &mut Spectrum,
        field: &mut Field,
        planes: Planes,
        how: Store,
        buffers: &mut TransposeBuffers,
    ) {
        let (nx, ny, half_x, rows) = (self.nx, self.ny, self.half_x, self.rows());
        let plane_len = nx * rows;
        let scratch_len = scratch_len(&[&self.fft_x_inverse, &self.fft_y_inverse]);
        debug_assert_eq!(field.shape, [nx, rows, spectrum.planes]);
        if self.pencils.layout.along_y == 1 {
            field.data.par_chunks_mut(plane_len).zip(spectrum.data.par_chunks_mut(half_x * ny)).enumerate().for_each(
                |(plane, (target, spectrum))| {
                    if !planes.contains(plane) {
                        return;
                    }
                    with_buffers(plane_len / 2, scratch_len, |packed, scratch| {
                        self.fft_y_inverse.process(spectrum, scratch);
                        self.inverse_x(spectrum, rows, packed, target, how, scratch);
                    })
                },
            );
            return;
        }
        let strips = self.strips();
        let (selected, planes) = (planes, spectrum.planes);
        let y_sides: Vec<usize> = strips.iter().map(|strip| strip.y_side).collect();
        buffers.send.resize(planes * y_sides.iter().sum::<usize>(), Complex64::default());
        let wavenumbers = self.own_wavenumbers().len();
        let per_plane = pieces_per_plane(&mut buffers.send, planes, &y_sides);
        spectrum.data.par_chunks_mut(wavenumbers * ny).zip(per_plane).enumerate().for_each(
            |(index, (plane, mut pieces))| {
                if !selected.contains(index) {
                    return;
                }
                with_buffers(0, scratch_len, |_, scratch| self.fft_y_inverse.process(plane, scratch));
                for (piece, strip) in pieces.iter_mut().zip(&strips) {
                    for (values, line) in piece.chunks_exact_mut(strip.rows.len()).zip(plane.chunks_exact(ny)) {
                        values.copy_from_slice(&line[strip.rows.clone()]);
                    }
                }
            },
        );
        let x_sides: Vec<usize> = strips.iter().map(|strip| strip.x_side).collect();
        self.trade_within_layer(&strips, planes, &y_sides, &x_sides, buffers);
        let received = &buffers.receive;
        field.data.par_chunks_mut(plane_len).enumerate().for_each(|(plane, target)| {
            if !selected.contains(plane) {
                return;
            }
            with_buffers(plane_len / 2 + half_x * rows, scratch_len, |buffer, scratch| {
                let (packed, spectrum) = buffer.split_at_mut(plane_len / 2);
                for (strip, start) in strips.iter().zip(piece_starts(planes, &x_sides, plane)) {
                    let range = strip.wavenumbers.start * rows..strip.wavenumbers.end * rows;
                    spectrum[range].copy_from_slice(&received[start..][..strip.x_side]);
                }
                self.inverse_x(spectrum, rows, packed, target, how, scratch);
            })
        });
    }

    /// The z stage over `spectra` (this rank's lines, each of any number of planes): blocks of up
    /// to `LINES_PER_BLOCK` consecutive z-lines, gathered into contiguous lines (z fastest, one
    /// line after the other) from the planes `read` gives (the other planes taken as zero and
    /// never read; `None`: not read at all), handed to `work` with the plane index of the
    /// block's first line, and scattered back to the planes `written` gives (the others, and an
    /// unknown with `None`, keep whatever they held; over layers the z transposes carry them
    /// there and back). The planes are those of the whole grid, the same on every rank. Where z
    /// is periodic the lines are z-spectra: the gather
    /// transforms them forward and the scatter back (unnormalized). Each line is handled by one
    /// thread with the same arithmetic whatever the block, so the thread count never changes a
    /// bit.
    pub fn for_each_line_block<const N: usize>(
        &self,
        spectra: [&mut LineSpectrum; N],
        read: [Option<Planes>; N],
        written: [Option<Planes>; N],
        work: impl Fn(usize, [&mut [Complex64]; N]) + Sync,
    ) {
        let (plane_len, first_line) = (spectra[0].lines, spectra[0].first_line);
        if plane_len == 0 {
            return;
        }
        let planes = spectra.each_ref().map(|spectrum| spectrum.planes);
        let fft_scratch = self.fft_z.as_ref().map_or(0, |(forward, inverse)| scratch_len(&[forward, inverse]));
        blocks_of(spectra, plane_len).into_par_iter().enumerate().for_each(|(block, mut pieces)| {
            let lines = pieces[0][0].len();
            let total: usize = planes.iter().sum::<usize>() * lines;
            with_buffers(total, fft_scratch, |local, scratch| {
                let mut rest = local;
                let mut gathered: Vec<&mut [Complex64]> = Vec::with_capacity(N);
                for ((pieces, &planes), &read) in pieces.iter().zip(&planes).zip(&read) {
                    let (lines_of, tail) = rest.split_at_mut(planes * lines);
                    match (&self.fft_z, read) {
                        (_, None) => {}
                        (Some((forward, _)), Some(which)) => forward.gather(pieces, which, lines_of, scratch),
                        (None, Some(which)) => gather(pieces, which, lines_of),
                    }
                    gathered.push(lines_of);
                    rest = tail;
                }
                let mut gathered: [&mut [Complex64]; N] = gathered.try_into().expect("N spectra");
                work(first_line + block * LINES_PER_BLOCK, gathered.each_mut().map(|lines| &mut **lines));
                for ((pieces, lines_of), written) in pieces.iter_mut().zip(gathered).zip(written) {
                    match (&self.fft_z, written) {
                        (_, None) => {}
                        (Some((_, inverse)), Some(which)) => inverse.scatter(lines_of, pieces, which, scratch),
                        (None, Some(which)) => scatter(lines_of, pieces, which),
                    }
                }
            })
        });
    }

    /// The window's counterpart of [`Self::for_each_line_block`] (`window`): per block of this
    /// rank's z-lines, the values of three spectra on `planes` only (plane indices of the lines,
    /// every plane of the grid), gathered into contiguous lines of `planes.len()` values in the
    /// order of `planes`, handed to `work` with the index of the block's first line, and
    /// scattered back to the same planes. No z transform: the lines stay in z.
    pub fn for_each_window_block(
        &self,
        spectra: [&mut LineSpectrum; 3],
        planes: &[usize],
        work: impl Fn(usize, [&mut [Complex64]; 3]) + Sync,
    ) {
        let (plane_len, first_line) = (spectra[0].lines, spectra[0].first_line);
        if plane_len == 0 {
            return;
        }
        let n = planes.len();
        blocks_of(spectra, plane_len).into_par_iter().enumerate().for_each(|(block, mut pieces)| {
            let lines = pieces[0][0].len();
            with_buffers(3 * n * lines, 0, |local, _| {
                let (u, rest) = local.split_at_mut(n * lines);
                let (v, w) = rest.split_at_mut(n * lines);
                for (pieces, gathered) in pieces.iter().zip([&mut *u, &mut *v, &mut *w]) {
                    for (i, &plane) in planes.iter().enumerate() {
                        for (line, value) in pieces[plane].iter().enumerate() {
                            gathered[line * n + i] = *value;
                        }
                    }
                }
                work(first_line + block * LINES_PER_BLOCK, [&mut *u, &mut *v, &mut *w]);
                for (pieces, gathered) in pieces.iter_mut().zip([&*u, &*v, &*w]) {
                    for (i, &plane) in planes.iter().enumerate() {
                        for (line, value) in pieces[plane].iter_mut().enumerate() {
                            *value = gathered[line * n + i];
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

/// One z transpose: per layer of the strip its rank, its z-lines, and the values exchanged with
/// it (f64 counts).
struct TransposePieces {
    members: Vec<usize>,
    lines_of: Vec<Range<usize>>,
    /// This rank's planes of that rank's lines.
    of_own_planes: Vec<usize>,
    /// That rank's planes of this rank's lines.
    of_own_lines: Vec<usize>,
}

/// One rank of this rank's layer in a y transpose ([`Transforms::strips`]).
struct Strip {
    rank: usize,
    wavenumbers: Range<usize>,
    rows: Range<usize>,
    /// Complex values per plane of its wavenumbers of this rank's rows.
    x_side: usize,
    /// Complex values per plane of this rank's wavenumbers of its rows.
    y_side: usize,
}

/// `buffer` holds, rank after rank of a transpose, `planes` pieces of `lengths[r]` values each:
/// per plane, its piece of every rank, so that planes are packed in parallel.
fn pieces_per_plane<'a>(
    buffer: &'a mut [Complex64],
    planes: usize,
    lengths: &[usize],
) -> Vec<Vec<&'a mut [Complex64]>> {
    let mut per_plane: Vec<Vec<&mut [Complex64]>> = (0..planes).map(|_| Vec::with_capacity(lengths.len())).collect();
    let mut rest = buffer;
    for &length in lengths {
        let (pieces, tail) = rest.split_at_mut(planes * length);
        rest = tail;
        if length > 0 {
            for (plane, piece) in per_plane.iter_mut().zip(pieces.chunks_exact_mut(length)) {
                plane.push(piece);
            }
        } else {
            per_plane.iter_mut().for_each(|plane| plane.push(&mut []));
        }
    }
    per_plane
}

/// Where plane `plane`'s piece of each rank starts in a buffer laid out as
/// [`pieces_per_plane`]'s.
fn piece_starts(planes: usize, lengths: &[usize], plane: usize) -> impl Iterator<Item = usize> + '_ {
    lengths.iter().scan(0, move |before, &length| {
        let start = *before + plane * length;
        *before += planes * length;
        Some(start)
    })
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

/// Per block of `LINES_PER_BLOCK` lines of `plane_len` a plane, the block's piece of every plane
/// of each of `spectra`.
fn blocks_of<const N: usize>(spectra: [&mut LineSpectrum; N], plane_len: usize) -> Vec<[Vec<&mut [Complex64]>; N]> {
    let mut per_spectrum = spectra.map(|spectrum| line_blocks(&mut spectrum.data, plane_len).into_iter());
    (0..plane_len.div_ceil(LINES_PER_BLOCK))
        .map(|_| per_spectrum.each_mut().map(|blocks| blocks.next().expect("one block per spectrum")))
        .collect()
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
