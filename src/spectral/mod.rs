//! Fast direct solvers for the Helmholtz (Eq. 18) and Poisson (Eq. 19) equations on the MAC
//! grid, in the way of CaNS: real FFTs along the periodic x and y axes diagonalize the 7-point
//! operator, leaving per wavenumber pair either a further FFT along a periodic z or one
//! tridiagonal system along a `wall` / `far-field` z. The solution is exact for the discrete
//! operator (round-off only).
//!
//! This module also owns the data movement: the x/y transforms work plane by plane, and the z
//! stage works on z-lines made contiguous by a transpose. These transposes are the points a
//! pencil decomposition over ranks would turn into all-to-all exchanges.
//!
//! Determinism: every FFT comes from one explicitly chosen rustfft planner (`plan`, the scalar
//! kernels), so the same kernels run on every machine whatever its SIMD features; each line is
//! transformed by one thread, so the thread count never changes a bit.

use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftDirection};
use std::sync::Arc;

use crate::config::Boundary;
use crate::grid::{Field, Grid, Location};

/// Forward and inverse plans of one length.
type FftPair = (Arc<dyn Fft<f64>>, Arc<dyn Fft<f64>>);

/// z-lines per parallel task of the z stage (also the batch of one z-FFT call).
const LINES_PER_TASK: usize = 32;

/// The one FFT planner of squirm: rustfft's scalar kernels, on every machine. Never the
/// auto-detecting `FftPlanner`, whose AVX and SSE kernels give different bits and are chosen by
/// the CPU at run time. Measured (`cargo bench --bench step -- fluid`, 2 threads): the scalar
/// kernels are as fast as the SSE ones here (64^3: 65 against 71 ns per cell per step; 128^3: 103
/// against 112), since f64 SSE is only two lanes wide; and unlike the SSE planner, which needs
/// SSE4.1 and would fall back to other kernels without it, they give the same bits on any CPU.
fn plan(length: usize, direction: FftDirection) -> Arc<dyn Fft<f64>> {
    rustfft::FftPlannerScalar::<f64>::new().plan_fft(length, direction)
}

/// Second-difference eigenvalue of mode `wavenumber` of a periodic axis of `count` points:
/// -(2/dx)^2 sin^2(pi k / n). `libm::sin` keeps it platform-independent.
pub fn periodic_eigenvalue(wavenumber: usize, count: usize, spacing: f64) -> f64 {
    let s = libm::sin(std::f64::consts::PI * wavenumber as f64 / count as f64);
    -4.0 * s * s / (spacing * spacing)
}

/// The z part of the operator for one kind of unknown: which rows there are and how the
/// boundary closes them.
#[derive(Debug, Clone)]
enum ZOperator {
    /// Periodic z: diagonalized by an FFT of length nz.
    Spectral { eigenvalues: Vec<f64> },
    /// Non-periodic z: row r reads lower[r] x[r-1] + diagonal[r] x[r] + upper[r] x[r+1] (times
    /// 1/dz^2). A `fixed` row holds a boundary value (x[r] = rhs[r]).
    Tridiagonal {
        lower: Vec<f64>,
        diagonal: Vec<f64>,
        upper: Vec<f64>,
        fixed: Vec<bool>,
        /// Pure Neumann closure: the Poisson operator is singular for the mean mode.
        singular_mean: bool,
    },
}

/// Which unknown a solver is for (its z location and closure).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unknown {
    /// A velocity component at `location`.
    Velocity(Location),
    /// The pressure increment phi at cell centres.
    PressureIncrement,
}

fn z_operator(grid: &Grid, unknown: Unknown) -> ZOperator {
    let nz = grid.cells[2];
    if grid.z_periodic() {
        let eigenvalues = (0..nz).map(|k| periodic_eigenvalue(k, nz, grid.spacing)).collect();
        return ZOperator::Spectral { eigenvalues };
    }
    let scale = 1.0 / (grid.spacing * grid.spacing);
    let at_faces = unknown == Unknown::Velocity(Location::FaceZ);
    let rows = if at_faces { nz + 1 } else { nz };
    let mut lower = vec![scale; rows];
    let mut diagonal = vec![-2.0 * scale; rows];
    let mut upper = vec![scale; rows];
    let mut fixed = vec![false; rows];
    lower[0] = 0.0;
    upper[rows - 1] = 0.0;
    let wall = grid.boundary_z == Boundary::Wall;
    let mut singular_mean = false;
    match (unknown, at_faces) {
        (Unknown::Velocity(_), true) if wall => {
            // w = 0 on the wall faces.
            for r in [0, rows - 1] {
                fixed[r] = true;
                diagonal[r] = 1.0;
                lower[r] = 0.0;
                upper[r] = 0.0;
            }
        }
        (Unknown::Velocity(_), true) => {
            // Far field, zero normal gradient about the boundary face: ghost w[-1] = w[1].
            upper[0] = 2.0 * scale;
            lower[rows - 1] = 2.0 * scale;
        }
        (Unknown::Velocity(_), false) => {
            // u, v: no-slip ghost = -value (wall) or zero gradient ghost = +value (far field).
            let ghost = if wall { -1.0 } else { 1.0 };
            diagonal[0] += ghost * scale;
            diagonal[rows - 1] += ghost * scale;
        }
        (Unknown::PressureIncrement, _) => {
            // Wall: zero normal gradient (w is prescribed there). Far field: phi = 0 on the
            // boundary face, an open boundary that lets the flow through.
            let ghost = if wall { 1.0 } else { -1.0 };
            diagonal[0] += ghost * scale;
            diagonal[rows - 1] += ghost * scale;
            singular_mean = wall;
        }
    }
    ZOperator::Tridiagonal { lower, diagonal, upper, fixed, singular_mean }
}

/// Solves `(shift + coefficient * L) x = rhs` for one unknown, L the discrete Laplacian with
/// that unknown's boundary closure. Helmholtz (Eq. 18): shift = 1, coefficient = -dt/(2 Re).
/// Poisson (Eq. 19): shift = 0, coefficient = 1 (the mean is fixed to zero where singular).
pub struct SpectralSolver {
    nx: usize,
    ny: usize,
    planes: usize,
    half_x: usize,
    fft_x_forward: Arc<dyn Fft<f64>>,
    fft_x_inverse: Arc<dyn Fft<f64>>,
    fft_y_forward: Arc<dyn Fft<f64>>,
    fft_y_inverse: Arc<dyn Fft<f64>>,
    fft_z: Option<FftPair>,
    eigen_x: Vec<f64>,
    eigen_y: Vec<f64>,
    operator: ZOperator,
    /// Spectrum in plane order: `ky + ny * (q + half_x * plane)`.
    spectrum: Vec<Complex64>,
    /// Spectrum in z-line order: `plane + planes * (ky + ny * q)`.
    lines: Vec<Complex64>,
}

impl SpectralSolver {
    pub fn new(grid: &Grid, unknown: Unknown) -> Self {
        let [nx, ny, nz] = grid.cells;
        let location = match unknown {
            Unknown::Velocity(location) => location,
            Unknown::PressureIncrement => Location::Centre,
        };
        let planes = grid.shape(location)[2];
        let half_x = nx / 2 + 1;
        let operator = z_operator(grid, unknown);
        let fft_z = matches!(operator, ZOperator::Spectral { .. })
            .then(|| (plan(nz, FftDirection::Forward), plan(nz, FftDirection::Inverse)));
        Self {
            nx,
            ny,
            planes,
            half_x,
            fft_x_forward: plan(nx, FftDirection::Forward),
            fft_x_inverse: plan(nx, FftDirection::Inverse),
            fft_y_forward: plan(ny, FftDirection::Forward),
            fft_y_inverse: plan(ny, FftDirection::Inverse),
            fft_z,
            eigen_x: (0..half_x).map(|q| periodic_eigenvalue(q, nx, grid.spacing)).collect(),
            eigen_y: (0..ny).map(|q| periodic_eigenvalue(q, ny, grid.spacing)).collect(),
            operator,
            spectrum: vec![Complex64::default(); half_x * ny * planes],
            lines: vec![Complex64::default(); half_x * ny * planes],
        }
    }

    /// Bytes held by the solver's buffers.
    pub fn workspace_bytes(&self) -> usize {
        (self.spectrum.len() + self.lines.len()) * std::mem::size_of::<Complex64>()
    }

    /// Overwrite `field` (the right-hand side) with the solution.
    pub fn solve(&mut self, field: &mut Field, shift: f64, coefficient: f64) {
        debug_assert_eq!(field.shape, [self.nx, self.ny, self.planes]);
        self.forward_xy(field);
        self.transpose_to_lines();
        self.solve_lines(shift, coefficient);
        self.transpose_to_planes();
        self.inverse_xy(field);
    }

    /// Real FFT along x (two real rows per complex FFT), then complex FFT along y, plane by
    /// plane; each plane of the spectrum is stored y-line by y-line (`ky + ny * q`). All FFTs of a
    /// plane go to rustfft in one batched call.
    fn forward_xy(&mut self, field: &Field) {
        let (nx, ny, half_x) = (self.nx, self.ny, self.half_x);
        let (fft_x, fft_y) = (&self.fft_x_forward, &self.fft_y_forward);
        let plane_len = nx * ny;
        let scratch_len = scratch_len(&[fft_x, fft_y]);
        self.spectrum.par_chunks_mut(half_x * ny).enumerate().for_each(|(plane, out)| {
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

    /// Inverse of `forward_xy`, with the 1/(nx ny) normalization folded into the z stage.
    fn inverse_xy(&mut self, field: &mut Field) {
        let (nx, ny, half_x) = (self.nx, self.ny, self.half_x);
        let (fft_x, fft_y) = (&self.fft_x_inverse, &self.fft_y_inverse);
        let plane_len = nx * ny;
        let scratch_len = scratch_len(&[fft_x, fft_y]);
        field.data.par_chunks_mut(plane_len).zip(self.spectrum.par_chunks_mut(half_x * ny)).for_each(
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
                        for (i, value) in packed.iter().enumerate() {
                            row_a[i] = value.re;
                            rest[i] = value.im;
                        }
                    }
                })
            },
        );
    }

    fn transpose_to_lines(&mut self) {
        let (planes, stride) = (self.planes, self.half_x * self.ny);
        let spectrum = &self.spectrum;
        self.lines.par_chunks_mut(planes * LINES_PER_TASK).enumerate().for_each(|(task, out)| {
            for (offset, line_values) in out.chunks_mut(planes).enumerate() {
                let line = task * LINES_PER_TASK + offset;
                for (plane, value) in line_values.iter_mut().enumerate() {
                    *value = spectrum[line + stride * plane];
                }
            }
        });
    }

    fn transpose_to_planes(&mut self) {
        let (planes, stride) = (self.planes, self.half_x * self.ny);
        let lines = &self.lines;
        self.spectrum.par_chunks_mut(stride).enumerate().for_each(|(plane, out)| {
            for (line, value) in out.iter_mut().enumerate() {
                *value = lines[plane + planes * line];
            }
        });
    }

    /// The z stage: per wavenumber pair, an FFT-diagonal or tridiagonal solve.
    fn solve_lines(&mut self, shift: f64, coefficient: f64) {
        let (planes, ny) = (self.planes, self.ny);
        let normalization = 1.0 / (self.nx * self.ny) as f64;
        let (eigen_x, eigen_y, operator, fft_z) = (&self.eigen_x, &self.eigen_y, &self.operator, &self.fft_z);
        let fft_scratch = fft_z.as_ref().map_or(0, |(forward, inverse)| scratch_len(&[forward, inverse]));
        self.lines.par_chunks_mut(planes * LINES_PER_TASK).enumerate().for_each(|(task, values)| {
            with_buffers(fft_scratch, 0, |fft_buffer, _| {
                with_real_buffer(planes, |modified_upper| {
                    if let (ZOperator::Spectral { .. }, Some((forward, _))) = (operator, fft_z) {
                        forward.process_with_scratch(values, fft_buffer);
                    }
                    for (offset, line_values) in values.chunks_mut(planes).enumerate() {
                        let line = task * LINES_PER_TASK + offset;
                        let (ky, q) = (line % ny, line / ny);
                        let in_plane = eigen_x[q] + eigen_y[ky];
                        let mean_mode = q == 0 && ky == 0;
                        match operator {
                            ZOperator::Spectral { eigenvalues } => {
                                let total = normalization / planes as f64;
                                for (kz, value) in line_values.iter_mut().enumerate() {
                                    let diagonal = shift + coefficient * (in_plane + eigenvalues[kz]);
                                    *value = if diagonal == 0.0 {
                                        Complex64::default()
                                    } else {
                                        *value * (total / diagonal)
                                    };
                                }
                            }
                            ZOperator::Tridiagonal { lower, diagonal, upper, fixed, singular_mean } => {
                                let pin_first = *singular_mean && mean_mode && shift == 0.0;
                                solve_tridiagonal(
                                    line_values,
                                    |r| {
                                        if fixed[r] || (pin_first && r == 0) {
                                            (0.0, 1.0, 0.0)
                                        } else {
                                            (
                                                coefficient * lower[r],
                                                shift + coefficient * (in_plane + diagonal[r]),
                                                coefficient * upper[r],
                                            )
                                        }
                                    },
                                    normalization,
                                    pin_first,
                                    modified_upper,
                                );
                            }
                        }
                    }
                    if let (ZOperator::Spectral { .. }, Some((_, inverse))) = (operator, fft_z) {
                        inverse.process_with_scratch(values, fft_buffer);
                    }
                })
            })
        });
    }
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
    static REAL_SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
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

/// A real scratch slice of `length` from this thread's buffer.
fn with_real_buffer<R>(length: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    REAL_SCRATCH.with(|cell| {
        let mut buffer = cell.borrow_mut();
        if buffer.len() < length {
            buffer.resize(length, 0.0);
        }
        f(&mut buffer[..length])
    })
}

/// Thomas algorithm for real tridiagonal rows `row(r) = (lower, diagonal, upper)` and a complex
/// right-hand side scaled by `scale`, solved in place. `zero_first` forces x[0] = 0 (the pinned
/// mean of a singular Neumann problem).
fn solve_tridiagonal(
    values: &mut [Complex64],
    row: impl Fn(usize) -> (f64, f64, f64),
    scale: f64,
    zero_first: bool,
    modified_upper: &mut [f64],
) {
    let n = values.len();
    if zero_first {
        values[0] = Complex64::default();
    }
    let (_, diagonal, upper) = row(0);
    modified_upper[0] = upper / diagonal;
    values[0] *= scale / diagonal;
    for r in 1..n {
        let (lower, diagonal, upper) = row(r);
        let pivot = diagonal - lower * modified_upper[r - 1];
        modified_upper[r] = upper / pivot;
        values[r] = (values[r] * scale - values[r - 1] * lower) / pivot;
    }
    for r in (0..n - 1).rev() {
        let next = values[r + 1];
        values[r] -= next * modified_upper[r];
    }
}
