//! The response near the points along a periodic z ([`super::Projection::solve_near`]), for the
//! iterations of the implicit coupling: a convolution along z over the few planes the points
//! reach, in place of the z stage's transforms of every z-line.
//!
//! Along a periodic z every operator of Eqs. 18-20 is a multiplier of the z-modes. Per
//! wavenumber pair (q, ky), with h the Helmholtz multiplier scale / (1 + c (lambda_xy +
//! lambda_z)) (Eq. 18), pi the Poisson multiplier 1 / (lambda_xy + lambda_z) (Eq. 19; zero for
//! the mean) and D the difference multipliers, u* of the right-hand sides (f, g, e) of u, v, w is
//!
//!   psi = pi h (Dx f + Dy g + Dz e)                       (dt phi, Eq. 19)
//!   u = h f + conj(Dx) psi,  v = h g + conj(Dy) psi,  w = h e + conj(Dz) psi   (Eq. 20)
//!
//! and along z, with s = Dx f + Dy g (Dx and Dy are the same on every plane),
//!
//!   u = A * f + conj(Dx) (B * s + C * e),  v likewise,  w = A * e + C~ * s + E * e,
//!
//! where * is the periodic convolution along z and A, B, C, E are the inverse z transforms of h,
//! pi h, pi h Dz and pi h |Dz|^2 (A, B and E are real: their multipliers are real and even in
//! k_z), and C~(d) = C(-d) (Dz(-k) = conj Dz(k)). Where the right-hand sides are zero off n
//! planes and u* is wanted on the same n planes, the convolutions need the kernels at the
//! offsets between those planes only: seven products per pair of them (five real kernels times
//! complex values, two complex), about 36 n^2 floating-point operations a line, against six
//! FFTs of length nz a line (about 30 nz log2 nz) for the z stage, and no memory traffic over
//! the planes the points do not reach. The
//! result is the z stage's to round-off: the same operator, evaluated in another order.
//!
//! Determinism: each line's kernels are computed by the same arithmetic (one inverse FFT of the
//! z stage's kernel) whichever rank, block or thread holds the line, and each output is a sum
//! in plane order, so the result does not depend on the rank count or the thread count.

use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::transforms::Transforms;
use super::{LineEquation, LineMode};

/// Whether the window is worth it for `planes` near planes of `nz`: while 2 n^2 <= nz log2 nz
/// it needs at most 0.6 times the z stage's floating-point operations (module documentation),
/// a margin for the batched transforms' better use of the vector units; that takes the
/// monolayers and obstacle cases at a/dx 5 (15 planes of 80 or more). The kernels' reach must
/// stay within a quarter of the box (their memory a line is then at most 1.25 z-lines of a
/// complex field).
pub fn is_worth_it(planes: usize, reach: usize, nz: usize) -> bool {
    let log2 = usize::BITS - nz.leading_zeros();
    planes > 0 && 2 * planes * planes <= nz * log2 as usize && 4 * reach <= nz
}

/// The largest periodic distance between two of `planes` (plane indices of a periodic axis of
/// `nz` planes): the offsets the window's kernels must reach.
pub fn reach(planes: &[usize], nz: usize) -> usize {
    let mut largest = 0;
    for &a in planes {
        for &b in planes {
            let forward = (a + nz - b) % nz;
            largest = largest.max(forward.min(nz - forward));
        }
    }
    largest
}

/// The kernels A, B, E (real) and C (complex) of every z-line of this rank, at the offsets
/// -reach..=reach, for one Helmholtz equation.
pub struct NearWindow {
    pub reach: usize,
    pub helmholtz: (f64, f64),
    first_line: usize,
    /// Per line: A, B, E (2 reach + 1 each), then C (2 reach + 1 complex values as re, im).
    kernels: Vec<f64>,
}

impl NearWindow {
    /// The kernels of `lines` (z-lines of this rank, as [`Transforms::wavenumbers`] counts them)
    /// for the Helmholtz equation `helmholtz` with the z eigenvalues `eigenvalues`.
    pub fn new(
        transforms: &Transforms,
        lines: std::ops::Range<usize>,
        eigenvalues: &[f64],
        helmholtz: LineEquation,
        reach: usize,
    ) -> Self {
        let nz = eigenvalues.len();
        let width = 2 * reach + 1;
        let poisson = LineEquation { shift: 0.0, coefficient: 1.0, scale: 1.0 };
        let (_, inverse) = transforms.fft_z.as_ref().expect("the window is for a periodic z");
        let scratch_len = inverse.scratch_len();
        let mut kernels = vec![0.0; lines.len() * 5 * width];
        kernels.par_chunks_mut(5 * width).enumerate().for_each_init(
            || (vec![Complex64::default(); 4 * nz], vec![Complex64::default(); scratch_len]),
            |(spectra, scratch), (line, kernel)| {
                let mode = LineMode::of(transforms, lines.start + line);
                for (k, eigenvalue) in eigenvalues.iter().enumerate() {
                    let h = helmholtz.spectral_multiplier(mode.in_plane, *eigenvalue).unwrap_or(0.0);
                    let pi_h = poisson.spectral_multiplier(mode.in_plane, *eigenvalue).unwrap_or(0.0) * h;
                    let along_z = transforms.difference_z[k];
                    spectra[k] = Complex64::new(h, 0.0);
                    spectra[nz + k] = Complex64::new(pi_h, 0.0);
                    spectra[2 * nz + k] = Complex64::new(pi_h * along_z.norm_sqr(), 0.0);
                    spectra[3 * nz + k] = along_z * pi_h;
                }
                inverse.process(spectra, scratch);
                // Index i of a kernel holds the offset i - reach, value (i - reach) mod nz of
                // the transform.
                let at = |index: usize| (index + nz - reach) % nz;
                for (index, value) in kernel[..3 * width].iter_mut().enumerate() {
                    *value = spectra[(index / width) * nz + at(index % width)].re;
                }
                for index in 0..width {
                    let value = spectra[3 * nz + at(index)];
                    kernel[3 * width + 2 * index] = value.re;
                    kernel[3 * width + 2 * index + 1] = value.im;
                }
            },
        );
        Self { reach, helmholtz: (helmholtz.coefficient, helmholtz.scale), first_line: lines.start, kernels }
    }

    /// Bytes of the kernels.
    pub fn bytes(&self) -> usize {
        self.kernels.len() * std::mem::size_of::<f64>()
    }

    /// The index into a kernel of the offset from plane `from` to plane `to` of `nz`
    /// (-reach..=reach stored from 0).
    pub fn offset_index(&self, to: usize, from: usize, nz: usize) -> usize {
        let forward = (to + nz - from) % nz;
        if forward <= nz / 2 { self.reach + forward } else { self.reach + forward - nz }
    }

    /// u*, v*, w* on the near planes of z-line `line` from the right-hand sides there, in place
    /// (`u`, `v`, `w`: one value per near plane, in plane order), `offsets[a * n + b]` the
    /// [`Self::offset_index`] from near plane b to near plane a.
    pub fn apply(
        &self,
        transforms: &Transforms,
        line: usize,
        offsets: &[usize],
        [u, v, w]: [&mut [Complex64]; 3],
        sums: &mut [Complex64],
    ) {
        let n = u.len();
        let width = 2 * self.reach + 1;
        let kernel = &self.kernels[(line - self.first_line) * 5 * width..][..5 * width];
        let (a, rest) = kernel.split_at(width);
        let (b, rest) = rest.split_at(width);
        let (e, c) = rest.split_at(width);
        let (q, ky) = transforms.wavenumbers(line);
        let (along_x, along_y) = (transforms.difference_x[q], transforms.difference_y[ky]);
        let (s, rest) = sums.split_at_mut(n);
        for (s, (u, v)) in s.iter_mut().zip(u.iter().zip(v.iter())) {
            *s = along_x * *u + along_y * *v;
        }
        // Per near plane: A * f, A * g, A * e + C~ * s + E * e, and psi = B * s + C * e.
        let outputs = &mut rest[..4 * n];
        for (to, output) in outputs.chunks_exact_mut(4).enumerate() {
            let mut sum = [Complex64::default(); 4];
            for from in 0..n {
                let d = offsets[to * n + from];
                let mirrored = 2 * self.reach - d;
                let (c_here, c_mirrored) =
                    (Complex64::new(c[2 * d], c[2 * d + 1]), Complex64::new(c[2 * mirrored], c[2 * mirrored + 1]));
                sum[0] += u[from] * a[d];
                sum[1] += v[from] * a[d];
                sum[2] += w[from] * a[d] + s[from] * c_mirrored + w[from] * e[d];
                sum[3] += s[from] * b[d] + w[from] * c_here;
            }
            output.copy_from_slice(&sum);
        }
        for (to, output) in outputs.chunks_exact(4).enumerate() {
            u[to] = output[0] + along_x.conj() * output[3];
            v[to] = output[1] + along_y.conj() * output[3];
            w[to] = output[2];
        }
    }
}
