//! Stages 2-4 of the fluid step (Eqs. 18-20) in one trip through Fourier space. Per z-line of
//! the wavenumber pair (q, ky): the three Crank-Nicolson solves (1 - dt/(2 Re) L) u# = rhs
//! (Eq. 18), the divergence D . u# with D the multipliers of the forward differences along x
//! and y (and a periodic z; the plain difference along a bounded z), the Poisson solve
//! L phi = D . u# / dt (Eq. 19) and u* = u# - dt G phi with G = -conj(D) (Eq. 20). The discrete
//! divergence of the discrete gradient is the 7-point Laplacian L, which the line solves invert
//! exactly, so u* is divergence free to round-off as before.
//!
//! Cost per step: three forward and four inverse transforms (the fourth for phi), one pass of
//! the z stage; before, four separate solves (four forward, four inverse, two transposes each)
//! and a divergence and a gradient pass over the grid.

use rustfft::num_complex::Complex64;

use super::line_fft::FftKernel;
use super::transforms::{LineSpectrum, Spectrum, Store, Transforms, TransposeBuffers};
use super::window::{self, NearWindow};
use super::{LineEquation, LineMode, Unknown, ZOperator, with_real_buffer, z_operator};
use crate::config::Boundary;
use crate::grid::{Field, Grid, Location, Planes, VELOCITY_LOCATIONS};

/// Whether a solve keeps phi for the pressure, or only uses it to project u.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pressure {
    Keep,
    Drop,
}

/// Plans, line operators and the spectra of u, v, w and phi (never saved): in plane order for
/// the x/y transforms of this rank's planes, and this rank's z-lines for the z stage.
pub struct Projection {
    transforms: Transforms,
    /// The z operator of u and v (cell-centred along z), and w's (on the z faces) where it is
    /// another one: a bounded z (with a periodic z it is the same).
    horizontal_velocity_operator: ZOperator,
    vertical_velocity_operator: Option<ZOperator>,
    pressure_operator: ZOperator,
    velocity_spectra: [Spectrum; 3],
    pressure_spectrum: Spectrum,
    velocity_lines: [LineSpectrum; 3],
    pressure_lines: LineSpectrum,
    /// Scratch of the transposes (empty on one rank).
    transpose_buffers: TransposeBuffers,
    /// The kernels of [`Self::solve_near`] along a periodic z, made at its first call and
    /// again when the planes reach farther.
    window: Option<NearWindow>,
    /// The right-hand sides' spectra on this rank's planes near ([`Self::solve_keeping`]), in
    /// plane order.
    kept_near: [Vec<Complex64>; 3],
    boundary_z: Boundary,
    spacing: f64,
}

impl Projection {
    pub fn new(grid: &Grid) -> Self {
        let transforms = Transforms::new(grid, FftKernel::default());
        let velocity_spectra = VELOCITY_LOCATIONS.map(|location| transforms.spectrum(grid.shape(location)[2]));
        let pressure_spectrum = transforms.spectrum(grid.shape(Location::Centre)[2]);
        let velocity_lines = VELOCITY_LOCATIONS.map(|location| transforms.line_spectrum(grid.whole_shape(location)[2]));
        let pressure_lines = transforms.line_spectrum(grid.cells[2]);
        Self {
            velocity_lines,
            pressure_lines,
            transpose_buffers: TransposeBuffers::default(),
            window: None,
            kept_near: Default::default(),
            horizontal_velocity_operator: z_operator(grid, Unknown::Velocity(Location::FaceX)),
            vertical_velocity_operator: (!grid.z_periodic())
                .then(|| z_operator(grid, Unknown::Velocity(Location::FaceZ))),
            pressure_operator: z_operator(grid, Unknown::PressureIncrement),
            velocity_spectra,
            pressure_spectrum,
            transforms,
            boundary_z: grid.boundary_z,
            spacing: grid.spacing,
        }
    }

    /// Bytes held by the four spectra (and, over ranks, their line copies and the transposes'
    /// scratch), the kept right-hand sides near the points and the window's kernels.
    pub fn workspace_bytes(&self) -> usize {
        let values: usize = self.velocity_spectra.iter().chain([&self.pressure_spectrum]).map(|s| s.data.len()).sum();
        let lines: usize = self.velocity_lines.iter().chain([&self.pressure_lines]).map(|s| s.len()).sum();
        let window = self.window.as_ref().map_or(0, NearWindow::bytes);
        let kept: usize = self.kept_near.iter().map(Vec::capacity).sum();
        (values + lines + kept + self.transpose_buffers.capacity()) * std::mem::size_of::<Complex64>() + window
    }

    /// [`Self::solve`] for right-hand sides that are zero off the planes `near` (the whole
    /// grid's), u* wanted on those planes only and phi not: along a periodic z, where the planes
    /// are few, by the convolutions of [`window`] (the same operator to round-off); otherwise by
    /// the z stage. The spectra of the other planes are left as they were.
    pub fn solve_near(&mut self, right_hand_side: &[Field; 3], near: &[bool], coefficient: f64, dt: f64) {
        let nz = self.pressure_lines.planes;
        let marked: Vec<usize> = (0..near.len()).filter(|&plane| near[plane]).collect();
        let reach = window::reach(&marked, nz);
        let eigenvalues = match &self.horizontal_velocity_operator {
            ZOperator::Spectral { eigenvalues } if window::is_worth_it(marked.len(), reach, nz) => eigenvalues,
            _ => {
                return self.solve(
                    right_hand_side,
                    Planes::Marked(near),
                    Planes::Marked(near),
                    Pressure::Drop,
                    coefficient,
                    dt,
                );
            }
        };
        let transforms = &self.transforms;
        let helmholtz = LineEquation { shift: 1.0, coefficient, scale: transforms.normalization(nz) };
        let made_for =
            |window: &NearWindow| window.reach >= reach && window.helmholtz == (coefficient, helmholtz.scale);
        if !self.window.as_ref().is_some_and(made_for) {
            self.window = Some(NearWindow::new(transforms, transforms.own_lines(), eigenvalues, helmholtz, reach));
        }
        self.forward(right_hand_side, Planes::Marked(near));
        let (transforms, window) = (&self.transforms, self.window.as_ref().expect("made above"));
        let n = marked.len();
        let offsets: Vec<usize> =
            marked.iter().flat_map(|&to| marked.iter().map(move |&from| window.offset_index(to, from, nz))).collect();
        let [u, v, w] = &mut self.velocity_lines;
        transforms.for_each_window_block([u, v, w], &marked, |first, [u, v, w]| {
            let mut sums = vec![Complex64::default(); 5 * n];
            for (line, ((u, v), w)) in u.chunks_mut(n).zip(v.chunks_mut(n)).zip(w.chunks_mut(n)).enumerate() {
                window.apply(transforms, first + line, &offsets, [u, v, w], &mut sums);
            }
        });
    }

    /// Eqs. 18-20 for the right-hand sides `right_hand_side` of the three Helmholtz equations
    /// (1 + coefficient L) u# = rhs, coefficient = -dt/(2 Re): u* is left in spectral form on
    /// the planes `written`, for [`Self::write_velocity`] of those planes or fewer, and, if
    /// `pressure` keeps it, phi on every plane for [`Self::add_pressure_increment`]. The
    /// right-hand sides are read on `planes` only and taken as zero elsewhere. Planes are the
    /// whole grid's, the same on every rank; the spectra of the planes neither read nor
    /// written are left as they were.
    pub fn solve(
        &mut self,
        right_hand_side: &[Field; 3],
        planes: Planes,
        written: Planes,
        pressure: Pressure,
        coefficient: f64,
        dt: f64,
    ) {
        self.forward(right_hand_side, planes);
        self.z_stage(planes, written, pressure, coefficient, dt);
    }

    /// The fluid step's [`Self::solve`] (every plane read, p kept) in two parts, for the
    /// implicit coupling: this one leaves u* on the planes `near` for [`Self::write_velocity`]
    /// of them, and keeps the right-hand sides' spectra, on the other planes where they are and
    /// on `near` in a copy; [`Self::finish`] then solves for them plus a change on `near`.
    /// Between the two only [`Self::solve_near`] (or [`Self::solve`] reading and writing
    /// `near` only) may use the projection.
    pub fn solve_keeping(&mut self, right_hand_side: &[Field; 3], near: &[bool], coefficient: f64, dt: f64) {
        let own_near = Planes::Marked(near).own_part(&self.transforms.pencils);
        let plane_len = self.transforms.plane_len();
        for (((field, spectrum), lines), kept) in right_hand_side
            .iter()
            .zip(&mut self.velocity_spectra)
            .zip(&mut self.velocity_lines)
            .zip(&mut self.kept_near)
        {
            self.transforms.forward_xy(field, Planes::All, spectrum, &mut self.transpose_buffers);
            kept.clear();
            for (plane, values) in spectrum.data.chunks(plane_len).enumerate() {
                if own_near.contains(plane) {
                    kept.extend_from_slice(values);
                }
            }
            self.transforms.planes_to_lines(spectrum, lines, &mut self.transpose_buffers);
        }
        self.z_stage(Planes::All, Planes::Marked(near), Pressure::Drop, coefficient, dt);
    }

    /// The rest of [`Self::solve_keeping`]'s solve: the kept right-hand sides plus
    /// `right_hand_side`, zero off the planes `near`, solved on every plane, p kept, for
    /// [`Self::write_velocity`] of every plane and [`Self::add_pressure_increment`].
    pub fn finish(&mut self, right_hand_side: &[Field; 3], near: &[bool], coefficient: f64, dt: f64) {
        let own_near = Planes::Marked(near).own_part(&self.transforms.pencils);
        let plane_len = self.transforms.plane_len();
        for (((field, spectrum), lines), kept) in
            right_hand_side.iter().zip(&mut self.velocity_spectra).zip(&mut self.velocity_lines).zip(&self.kept_near)
        {
            self.transforms.forward_xy(field, own_near, spectrum, &mut self.transpose_buffers);
            let mut kept = kept.chunks_exact(plane_len);
            for (plane, values) in spectrum.data.chunks_mut(plane_len).enumerate() {
                if own_near.contains(plane) {
                    let kept = kept.next().expect("a kept plane for every plane near");
                    values.iter_mut().zip(kept).for_each(|(value, kept)| *value += kept);
                }
            }
            self.transforms.planes_to_lines(spectrum, lines, &mut self.transpose_buffers);
        }
        self.z_stage(Planes::All, Planes::All, Pressure::Keep, coefficient, dt);
    }

    /// x and y transforms of the right-hand sides on `planes` (the whole grid's), into the
    /// z stage's lines.
    fn forward(&mut self, right_hand_side: &[Field; 3], planes: Planes) {
        let own = planes.own_part(&self.transforms.pencils);
        for ((field, spectrum), lines) in
            right_hand_side.iter().zip(&mut self.velocity_spectra).zip(&mut self.velocity_lines)
        {
            self.transforms.forward_xy(field, own, spectrum, &mut self.transpose_buffers);
            self.transforms.planes_to_lines(spectrum, lines, &mut self.transpose_buffers);
        }
    }

    /// The z stage of Eqs. 18-20 on the lines of u, v, w, read on `planes` and written on
    /// `written` (the whole grid's), phi on every plane if `pressure` keeps it.
    fn z_stage(&mut self, planes: Planes, written: Planes, pressure: Pressure, coefficient: f64, dt: f64) {
        let transforms = &self.transforms;
        transforms.lines_for_output(&mut self.pressure_spectrum, &mut self.pressure_lines);
        let nz = self.pressure_lines.planes;
        let [u, v, w] = &mut self.velocity_lines;
        let w_planes = w.planes;
        let helmholtz_scale = transforms.normalization(nz);
        let (horizontal_operator, pressure_operator) = (&self.horizontal_velocity_operator, &self.pressure_operator);
        let vertical_operator = self.vertical_velocity_operator.as_ref();
        let (inverse_dt, gradient_factor) = (1.0 / dt, dt / self.spacing);
        let (inverse_spacing, far_field) = (1.0 / self.spacing, self.boundary_z == Boundary::FarField);
        let spectra = [u, v, w, &mut self.pressure_lines];
        // phi is computed, not read: only u, v and w are gathered (and transformed along a
        // periodic z), from the planes they were transformed on; u, v and w are scattered back
        // to the planes wanted, phi to every plane if it is kept.
        let keep = pressure == Pressure::Keep;
        let (read, wanted) = (Some(planes), Some(written));
        transforms.for_each_line_block(
            spectra,
            [read, read, read, None],
            [wanted, wanted, wanted, keep.then_some(Planes::All)],
            |first, [u, v, w, phi]| {
                let mode = |line: usize| LineMode::of(transforms, first + line);
                let scratch_len = vertical_operator.unwrap_or(horizontal_operator).scratch_len();
                with_real_buffer(scratch_len, |scratch| {
                    // Eq. (18).
                    let helmholtz = LineEquation { shift: 1.0, coefficient, scale: helmholtz_scale };
                    match vertical_operator {
                        None => horizontal_operator.solve_lines(&mut [u, v, w], helmholtz, mode, scratch),
                        Some(vertical_operator) => {
                            horizontal_operator.solve_lines(&mut [u, v], helmholtz, mode, scratch);
                            vertical_operator.solve_lines(&mut [w], helmholtz, mode, scratch);
                        }
                    }
                    // Eq. (19): lap(phi) = div(u#)/dt.
                    for (line, phi) in phi.chunks_mut(nz).enumerate() {
                        let (q, ky) = transforms.wavenumbers(first + line);
                        let (along_x, along_y) = (transforms.difference_x[q], transforms.difference_y[ky]);
                        let (u, v) = (&u[line * nz..][..nz], &v[line * nz..][..nz]);
                        let w = &w[line * w_planes..][..w_planes];
                        if transforms.fft_z.is_some() {
                            for k in 0..nz {
                                let along_z = transforms.difference_z[k];
                                phi[k] = (along_x * u[k] + along_y * v[k] + along_z * w[k]) * inverse_dt;
                            }
                        } else {
                            for k in 0..nz {
                                phi[k] = (along_x * u[k] + along_y * v[k] + (w[k + 1] - w[k]) * inverse_spacing)
                                    * inverse_dt;
                            }
                        }
                    }
                    let poisson = LineEquation { shift: 0.0, coefficient: 1.0, scale: 1.0 };
                    pressure_operator.solve_lines(&mut [phi], poisson, mode, scratch);
                    // Eq. (20): u* = u# - dt grad(phi), the gradient's multiplier -conj(D).
                    for (line, phi) in phi.chunks(nz).enumerate() {
                        let (q, ky) = transforms.wavenumbers(first + line);
                        let (gradient_x, gradient_y) =
                            (transforms.difference_x[q].conj() * dt, transforms.difference_y[ky].conj() * dt);
                        let (u, v) = (&mut u[line * nz..][..nz], &mut v[line * nz..][..nz]);
                        let w = &mut w[line * w_planes..][..w_planes];
                        for k in 0..nz {
                            u[k] += gradient_x * phi[k];
                            v[k] += gradient_y * phi[k];
                        }
                        if transforms.fft_z.is_some() {
                            for k in 0..nz {
                                w[k] += transforms.difference_z[k].conj() * dt * phi[k];
                            }
                        } else {
                            // Interior faces; a wall's faces keep w = 0, a far field's see phi = 0 on
                            // the boundary face (ghost -phi).
                            for k in 1..nz {
                                w[k] -= (phi[k] - phi[k - 1]) * gradient_factor;
                            }
                            if far_field {
                                w[0] -= phi[0] * (2.0 * gradient_factor);
                                w[nz] += phi[nz - 1] * (2.0 * gradient_factor);
                            }
                        }
                    }
                })
            },
        );
        if !keep {
            transforms.return_output_lines(&mut self.pressure_lines, &mut self.pressure_spectrum);
        }
    }

    /// u* of the last [`Self::solve`] stored into (or added to) the planes of `velocity` that
    /// `planes` (the whole grid's) selects.
    pub fn write_velocity(&mut self, velocity: &mut [Field; 3], planes: Planes, how: Store) {
        let own = planes.own_part(&self.transforms.pencils);
        for ((lines, spectrum), field) in self.velocity_lines.iter_mut().zip(&mut self.velocity_spectra).zip(velocity) {
            self.transforms.lines_to_planes(lines, spectrum, &mut self.transpose_buffers);
            self.transforms.inverse_xy(spectrum, field, own, how, &mut self.transpose_buffers);
        }
    }

    /// p += phi of the last [`Self::solve`].
    pub fn add_pressure_increment(&mut self, pressure: &mut Field) {
        let transforms = &self.transforms;
        let buffers = &mut self.transpose_buffers;
        transforms.lines_to_planes(&mut self.pressure_lines, &mut self.pressure_spectrum, buffers);
        transforms.inverse_xy(&mut self.pressure_spectrum, pressure, Planes::All, Store::Add, buffers);
    }
}
