//! Fast direct solvers for the Helmholtz (Eq. 18) and Poisson (Eq. 19) equations on the MAC
//! grid, in the way of CaNS: real FFTs along the periodic x and y axes diagonalize the 7-point
//! operator, leaving per wavenumber pair either a further FFT along a periodic z or one
//! tridiagonal system along a `wall` / `far-field` z. The solution is exact for the discrete
//! operator (round-off only).
//!
//! [`Projection`] takes stages 2-4 of the fluid step (Eqs. 18-20) through Fourier space in one
//! trip: the staggered differences of the divergence and the gradient are diagonal along x and
//! y (and a periodic z) too, multipliers e^{2 pi i k/n} - 1 shifted by half a cell, so one
//! forward transform per velocity component, the three Crank-Nicolson solves, the Poisson solve
//! and the projection per z-line, and one inverse transform per component plus one for phi do
//! what four separate solves and two passes over the grid did before. [`SpectralSolver`] is the
//! same machinery for one unknown alone.
//!
//! `transforms` owns the data movement (x/y transforms plane by plane, the z stage on gathered
//! blocks of z-lines, whose gather and scatter also do the z transforms); `line_fft` the FFT of
//! one axis: squirm's own `batched_fft` (the default, `FftKernel::Batched`, for powers of two;
//! its lane arithmetic per instruction set in `lane_vector`; other lengths take rustfft's scalar
//! kernels) or rustfft's scalar kernels for every length (`FftKernel::RustfftScalar`, kept for
//! the benchmark's comparison).
//!
//! Determinism: both kernels give the same bits on every machine whatever its SIMD features
//! (rustfft's scalar planner is chosen explicitly; the batched kernel does the same IEEE
//! operations on every lane whatever instructions carry them); each line is transformed by one
//! thread, so the thread count never changes a bit.

mod batched_fft;
mod lane_vector;
mod line_fft;
mod projection;
mod transforms;
mod window;

pub use line_fft::FftKernel;
pub use projection::{Pressure, Projection};
pub use transforms::Store;

use crate::config::Boundary;
use crate::grid::{Field, Grid, Location, Planes};
use rustfft::num_complex::Complex64;
use transforms::{LineSpectrum, Spectrum, Transforms, TransposeBuffers};

/// Second-difference eigenvalue of mode `wavenumber` of a periodic axis of `count` points:
/// -(2/dx)^2 sin^2(pi k / n). `libm::sin` keeps it platform-independent.
pub fn periodic_eigenvalue(wavenumber: usize, count: usize, spacing: f64) -> f64 {
    let s = libm::sin(std::f64::consts::PI * wavenumber as f64 / count as f64);
    -4.0 * s * s / (spacing * spacing)
}

/// Fourier multiplier of the forward difference (f[i+1] - f[i])/dx for mode `wavenumber` of a
/// periodic axis of `count` points: (e^{i theta} - 1)/dx with theta = 2 pi k/n, written as
/// (-2 sin^2(theta/2) + i sin theta)/dx so that small angles lose no digits. The backward
/// difference (f[i] - f[i-1])/dx, the gradient onto faces, has minus its conjugate; their
/// product is `periodic_eigenvalue`.
fn difference_multiplier(wavenumber: usize, count: usize, spacing: f64) -> Complex64 {
    let half_angle = std::f64::consts::PI * wavenumber as f64 / count as f64;
    let s = libm::sin(half_angle);
    // The Nyquist mode's multiplier is real (-2/dx): no round-off imaginary part.
    let imaginary = if 2 * wavenumber == count { 0.0 } else { libm::sin(2.0 * half_angle) };
    Complex64::new(-2.0 * s * s, imaginary) / spacing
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

/// The equation of a z-line solve: `(shift + coefficient * L) x = scale * b`.
#[derive(Debug, Clone, Copy)]
struct LineEquation {
    shift: f64,
    coefficient: f64,
    scale: f64,
}

impl LineEquation {
    /// The solution's factor for a z-mode of in-plane eigenvalue `in_plane` and z eigenvalue
    /// `eigenvalue` (a periodic z): scale / (shift + coefficient (in_plane + eigenvalue)); None
    /// where that is singular (the Poisson mean, whose solution is zero).
    fn spectral_multiplier(&self, in_plane: f64, eigenvalue: f64) -> Option<f64> {
        let diagonal = self.shift + self.coefficient * (in_plane + eigenvalue);
        (diagonal != 0.0).then(|| self.scale / diagonal)
    }
}

/// A z-line's wavenumber pair (q, ky) as the line solve needs it: the in-plane eigenvalue, and
/// whether it is the mean mode (0, 0), where a singular Poisson problem fixes its free constant.
#[derive(Debug, Clone, Copy)]
struct LineMode {
    in_plane: f64,
    mean: bool,
}

impl LineMode {
    fn of(transforms: &Transforms, line: usize) -> Self {
        let (q, ky) = transforms.wavenumbers(line);
        LineMode { in_plane: transforms.eigen_x[q] + transforms.eigen_y[ky], mean: q == 0 && ky == 0 }
    }
}

/// Lines whose Thomas recurrences run side by side. Each line's recurrence is a chain of
/// dependent divisions, one row after the other; interleaving independent lines keeps the
/// divider busy instead of waiting on that chain. Every line gets the same operations in the
/// same order as alone, so the bits do not depend on it.
const INTERLEAVED_LINES: usize = 4;

impl ZOperator {
    /// Rows of a z-line of this unknown.
    fn rows(&self) -> usize {
        match self {
            ZOperator::Spectral { eigenvalues } => eigenvalues.len(),
            ZOperator::Tridiagonal { diagonal, .. } => diagonal.len(),
        }
    }

    /// Solve `equation` in place (b in, x out) for each of `unknowns`, unknowns of this
    /// operator: each consecutive z-lines of [`Self::rows`] values, line `i` of mode `mode(i)`.
    /// A spectral line holds z-modes; its multipliers are computed once for all the unknowns.
    /// `scratch` holds the Thomas algorithm's modified upper diagonals
    /// ([`Self::scratch_len`]).
    fn solve_lines(
        &self,
        unknowns: &mut [&mut [Complex64]],
        equation: LineEquation,
        mode: impl Fn(usize) -> LineMode,
        scratch: &mut [f64],
    ) {
        let LineEquation { shift, coefficient, scale } = equation;
        let rows = self.rows();
        match self {
            ZOperator::Spectral { eigenvalues } => {
                for line in 0..unknowns.first().map_or(0, |values| values.len() / rows) {
                    let in_plane = mode(line).in_plane;
                    for (k, eigenvalue) in eigenvalues.iter().enumerate() {
                        let multiplier = equation.spectral_multiplier(in_plane, *eigenvalue);
                        for values in unknowns.iter_mut() {
                            let value = &mut values[line * rows + k];
                            *value = multiplier.map_or(Complex64::default(), |multiplier| *value * multiplier);
                        }
                    }
                }
            }
            ZOperator::Tridiagonal { lower, diagonal, upper, fixed, singular_mean } => {
                let pins = *singular_mean && shift == 0.0;
                let row = |mode: LineMode, r: usize| {
                    if fixed[r] || (pins && mode.mean && r == 0) {
                        (0.0, 1.0, 0.0)
                    } else {
                        (
                            coefficient * lower[r],
                            shift + coefficient * (mode.in_plane + diagonal[r]),
                            coefficient * upper[r],
                        )
                    }
                };
                let group_len = rows * INTERLEAVED_LINES;
                for (group, values) in unknowns.iter_mut().flat_map(|values| values.chunks_mut(group_len).enumerate()) {
                    let first = group * INTERLEAVED_LINES;
                    if values.len() == group_len {
                        let modes: [LineMode; INTERLEAVED_LINES] = std::array::from_fn(|lane| mode(first + lane));
                        let pinned = modes.map(|mode| pins && mode.mean);
                        solve_tridiagonal(values, |lane, r| row(modes[lane], r), scale, pinned, scratch);
                    } else {
                        for (line, values) in values.chunks_mut(rows).enumerate() {
                            let mode = mode(first + line);
                            solve_tridiagonal(values, |_, r| row(mode, r), scale, [pins && mode.mean], scratch);
                        }
                    }
                }
            }
        }
    }

    /// Length of [`Self::solve_lines`]' scratch.
    fn scratch_len(&self) -> usize {
        self.rows() * INTERLEAVED_LINES
    }
}

/// Solves `(shift + coefficient * L) x = rhs` for one unknown, L the discrete Laplacian with
/// that unknown's boundary closure. Helmholtz (Eq. 18): shift = 1, coefficient = -dt/(2 Re).
/// Poisson (Eq. 19): shift = 0, coefficient = 1 (the mean is fixed to zero where singular).
/// The fluid step uses [`Projection`]; this is the same machinery for one unknown (the solver
/// tests, and the benchmark's reference forward-plus-inverse 3-D transform).
pub struct SpectralSolver {
    transforms: Transforms,
    operator: ZOperator,
    spectrum: Spectrum,
    lines: LineSpectrum,
    transpose_buffers: TransposeBuffers,
}

impl SpectralSolver {
    pub fn new(grid: &Grid, unknown: Unknown) -> Self {
        Self::with_fft_kernel(grid, unknown, FftKernel::default())
    }

    /// [`Self::new`] with the given FFT kernels (the benchmark times the old against the new).
    pub fn with_fft_kernel(grid: &Grid, unknown: Unknown, kernel: FftKernel) -> Self {
        let location = match unknown {
            Unknown::Velocity(location) => location,
            Unknown::PressureIncrement => Location::Centre,
        };
        let transforms = Transforms::new(grid, kernel);
        let spectrum = transforms.spectrum(grid.shape(location)[2]);
        let lines = transforms.line_spectrum(grid.whole_shape(location)[2]);
        Self {
            operator: z_operator(grid, unknown),
            transforms,
            spectrum,
            lines,
            transpose_buffers: TransposeBuffers::default(),
        }
    }

    /// Overwrite `field` (the right-hand side) with the solution.
    pub fn solve(&mut self, field: &mut Field, shift: f64, coefficient: f64) {
        let transforms = &self.transforms;
        let planes = self.lines.planes;
        let scale = transforms.normalization(planes);
        let operator = &self.operator;
        transforms.forward_xy(field, Planes::All, &mut self.spectrum, &mut self.transpose_buffers);
        transforms.planes_to_lines(&mut self.spectrum, &mut self.lines, &mut self.transpose_buffers);
        let equation = LineEquation { shift, coefficient, scale };
        transforms.for_each_line_block(
            [&mut self.lines],
            [Some(Planes::All)],
            [Some(Planes::All)],
            |first, [lines]| {
                with_real_buffer(operator.scratch_len(), |scratch| {
                    operator.solve_lines(&mut [lines], equation, |line| LineMode::of(transforms, first + line), scratch)
                })
            },
        );
        transforms.lines_to_planes(&mut self.lines, &mut self.spectrum, &mut self.transpose_buffers);
        transforms.inverse_xy(&mut self.spectrum, field, Planes::All, Store::Overwrite, &mut self.transpose_buffers);
    }
}

thread_local! {
    static REAL_SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// A real scratch slice of `length` from this thread's buffer (the Thomas algorithm's modified
/// upper diagonal).
fn with_real_buffer<R>(length: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    REAL_SCRATCH.with(|cell| {
        let mut buffer = cell.borrow_mut();
        if buffer.len() < length {
            buffer.resize(length, 0.0);
        }
        f(&mut buffer[..length])
    })
}

/// Thomas algorithm for `L` lines side by side, in place: `values` holds the lines one after
/// the other, line `lane`'s row r reads `row(lane, r) = (lower, diagonal, upper)` (real), its
/// complex right-hand side scaled by `scale`. `zero_first[lane]` forces that line's x[0] = 0
/// (the pinned mean of a singular Neumann problem). `modified_upper` holds `L` values a row.
fn solve_tridiagonal<const L: usize>(
    values: &mut [Complex64],
    row: impl Fn(usize, usize) -> (f64, f64, f64),
    scale: f64,
    zero_first: [bool; L],
    modified_upper: &mut [f64],
) {
    let n = values.len() / L;
    for lane in 0..L {
        if zero_first[lane] {
            values[lane * n] = Complex64::default();
        }
        let (_, diagonal, upper) = row(lane, 0);
        modified_upper[lane] = upper / diagonal;
        values[lane * n] *= scale / diagonal;
    }
    for r in 1..n {
        for lane in 0..L {
            let (lower, diagonal, upper) = row(lane, r);
            let pivot = diagonal - lower * modified_upper[(r - 1) * L + lane];
            modified_upper[r * L + lane] = upper / pivot;
            let i = lane * n + r;
            values[i] = (values[i] * scale - values[i - 1] * lower) / pivot;
        }
    }
    for r in (0..n - 1).rev() {
        for lane in 0..L {
            let i = lane * n + r;
            let next = values[i + 1];
            values[i] -= next * modified_upper[r * L + lane];
        }
    }
}
