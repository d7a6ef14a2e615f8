//! The direct Helmholtz (Eq. 18) and Poisson (Eq. 19) solvers for every z boundary kind:
//! (1) exact for the discrete operator: applying the 7-point operator with the boundary closure
//! (written out here, independently of the solver's eigenvalues and tridiagonal rows) to a
//! random field and solving gives the field back to round-off; (2) second order against the
//! continuous solution of a manufactured Poisson problem; (3) body-force driven channel flow
//! between walls reaches the Poiseuille parabola, shifted by exactly the O(dx^2) offset that the
//! half-cell wall ghost of the MAC grid implies.

use squirm::config::{Boundary, InitialFlow};
use squirm::fluid::{FluidParameters, FluidSolver, FluidState};
use squirm::grid::{Field, Grid, Location, VectorField};
use squirm::random::SplitMix64;
use squirm::spectral::{FftKernel, SpectralSolver, Unknown};

const BOUNDARIES: [Boundary; 3] = [Boundary::Periodic, Boundary::FarField, Boundary::Wall];

fn grid(boundary: Boundary, cells: [usize; 3]) -> Grid {
    let dx = 0.25;
    Grid::new(cells, cells.map(|n| n as f64 * dx), boundary)
}

/// Seeded values in [-1, 1).
fn random_field(shape: [usize; 3], seed: u64) -> Field {
    let mut random = SplitMix64(seed);
    let mut field = Field::zeros(shape);
    for value in &mut field.data {
        *value = 2.0 * random.uniform() - 1.0;
    }
    field
}

/// Value of `field` at (i, j, k) with k possibly one past either end, from the boundary rules:
/// `ghost_sign` is -1 for a zero value on the boundary face (half a cell out for centre
/// unknowns), +1 for zero gradient; w on faces mirrors about the boundary face.
fn value(field: &Field, grid: &Grid, unknown: Unknown, i: usize, j: usize, k: isize) -> f64 {
    let [nx, ny, planes] = field.shape;
    let i = i % nx;
    let j = j % ny;
    if (0..planes as isize).contains(&k) {
        return field.data[field.index(i, j, k as usize)];
    }
    if grid.boundary_z == Boundary::Periodic {
        return field.data[field.index(i, j, k.rem_euclid(planes as isize) as usize)];
    }
    let at_faces = unknown == Unknown::Velocity(Location::FaceZ);
    let sign = match (unknown, grid.boundary_z) {
        (Unknown::PressureIncrement, Boundary::Wall) => 1.0,
        (Unknown::PressureIncrement, _) => -1.0,
        (_, Boundary::Wall) => -1.0,
        _ => 1.0,
    };
    let mirror = match (at_faces, k < 0) {
        (true, true) => 1,
        (true, false) => planes as isize - 2,
        (false, true) => 0,
        (false, false) => planes as isize - 1,
    };
    sign * field.data[field.index(i, j, mirror as usize)]
}

/// (shift + coefficient * L) x with the closure of `unknown`; fixed (wall) w rows keep x.
fn apply(grid: &Grid, unknown: Unknown, x: &Field, shift: f64, coefficient: f64) -> Field {
    let [nx, ny, planes] = x.shape;
    let h2 = grid.spacing * grid.spacing;
    let mut out = Field::zeros(x.shape);
    let wall_faces = unknown == Unknown::Velocity(Location::FaceZ) && grid.boundary_z == Boundary::Wall;
    for k in 0..planes {
        for j in 0..ny {
            for i in 0..nx {
                let centre = x.data[x.index(i, j, k)];
                let index = out.index(i, j, k);
                if wall_faces && (k == 0 || k == planes - 1) {
                    out.data[index] = centre;
                    continue;
                }
                let kk = k as isize;
                let laplacian = (value(x, grid, unknown, i + 1, j, kk)
                    + value(x, grid, unknown, i + nx - 1, j, kk)
                    + value(x, grid, unknown, i, j + 1, kk)
                    + value(x, grid, unknown, i, j + ny - 1, kk)
                    + value(x, grid, unknown, i, j, kk + 1)
                    + value(x, grid, unknown, i, j, kk - 1)
                    - 6.0 * centre)
                    / h2;
                out.data[index] = shift * centre + coefficient * laplacian;
            }
        }
    }
    out
}

fn max_abs_difference(a: &Field, b: &Field) -> f64 {
    a.data.iter().zip(&b.data).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn mean(field: &Field) -> f64 {
    field.data.iter().sum::<f64>() / field.data.len() as f64
}

#[test]
fn solvers_invert_the_discrete_operator_to_round_off() {
    // Both FFT kernels; the batched one on power-of-two axes (16, 8, 32) and mixed with
    // rustfft's on the others (8, 6, 10).
    let runs =
        [([8, 6, 10], FftKernel::RustfftScalar), ([8, 6, 10], FftKernel::Batched), ([16, 8, 32], FftKernel::Batched)];
    for (cells, kernel) in runs {
        invert_the_discrete_operator(cells, kernel);
    }
}

fn invert_the_discrete_operator(cells: [usize; 3], kernel: FftKernel) {
    for boundary in BOUNDARIES {
        let grid = grid(boundary, cells);
        let unknowns = [
            (Unknown::Velocity(Location::FaceX), Location::FaceX),
            (Unknown::Velocity(Location::FaceZ), Location::FaceZ),
            (Unknown::PressureIncrement, Location::Centre),
        ];
        for (unknown, location) in unknowns {
            // Helmholtz for every unknown; Poisson (shift 0) only for the pressure increment,
            // the one unknown it is used for.
            let cases: &[(f64, f64)] =
                if unknown == Unknown::PressureIncrement { &[(1.0, -0.05), (0.0, 1.0)] } else { &[(1.0, -0.05)] };
            for &(shift, coefficient) in cases {
                let mut x = random_field(grid.shape(location), 42);
                if unknown == Unknown::Velocity(Location::FaceZ) && boundary == Boundary::Wall {
                    let plane = x.plane_len();
                    let last = x.data.len() - plane;
                    x.data[..plane].fill(0.0);
                    x.data[last..].fill(0.0);
                }
                let singular = shift == 0.0 && boundary != Boundary::FarField;
                if singular {
                    let m = mean(&x);
                    x.data.iter_mut().for_each(|v| *v -= m);
                }
                let mut solution = apply(&grid, unknown, &x, shift, coefficient);
                let mut solver = SpectralSolver::with_fft_kernel(&grid, unknown, kernel);
                solver.solve(&mut solution, shift, coefficient);
                if singular {
                    // The solver fixes the free constant its own way: compare up to a constant.
                    let m = mean(&solution);
                    solution.data.iter_mut().for_each(|v| *v -= m);
                }
                let error = max_abs_difference(&solution, &x);
                eprintln!("{cells:?} {kernel:?} {boundary:?} {unknown:?} shift {shift}: max error {error:e}");
                // Condition number of the Poisson operator here is ~ (L/dx)^2 ~ 100-1000: 1e-11
                // is round-off, any stencil, closure or transform mistake is O(1).
                assert!(error < 1e-11, "{cells:?} {kernel:?} {boundary:?} {unknown:?} shift {shift}: error {error:e}");
            }
        }
    }
}

/// Manufactured Poisson problem: phi = cos(2 pi x/Lx) cos(2 pi y/Ly) f(z) with f meeting the
/// pressure closure (periodic: cos 2 pi z/Lz; wall, zero gradient: cos pi z/Lz; far field, zero
/// on the faces: sin pi z/Lz). Returns the max error of the discrete solution.
fn poisson_error(boundary: Boundary, n: usize) -> f64 {
    let length = 2.0;
    let grid = Grid::new([n, n, n], [length; 3], boundary);
    let pi = std::f64::consts::PI;
    let (kz, profile): (f64, fn(f64) -> f64) = match boundary {
        Boundary::Periodic => (2.0 * pi / length, |s| s.cos()),
        Boundary::Wall => (pi / length, |s| s.cos()),
        Boundary::FarField => (pi / length, |s| s.sin()),
    };
    let k = 2.0 * pi / length;
    let exact = |p: [f64; 3]| (k * p[0]).cos() * (k * p[1]).cos() * profile(kz * p[2]);
    let mut rhs = Field::zeros(grid.shape(Location::Centre));
    let mut expected = Field::zeros(grid.shape(Location::Centre));
    for kk in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = grid.node_position(Location::Centre, [i, j, kk]);
                let index = rhs.index(i, j, kk);
                rhs.data[index] = -(2.0 * k * k + kz * kz) * exact(p);
                expected.data[index] = exact(p);
            }
        }
    }
    let mut solver = SpectralSolver::new(&grid, Unknown::PressureIncrement);
    solver.solve(&mut rhs, 0.0, 1.0);
    if boundary != Boundary::FarField {
        let shift = mean(&rhs) - mean(&expected);
        rhs.data.iter_mut().for_each(|v| *v -= shift);
    }
    max_abs_difference(&rhs, &expected)
}

#[test]
fn poisson_solutions_converge_at_second_order() {
    for boundary in BOUNDARIES {
        let coarse = poisson_error(boundary, 16);
        let fine = poisson_error(boundary, 32);
        let ratio = coarse / fine;
        eprintln!("{boundary:?}: Poisson error 16^3 {coarse:e}, 32^3 {fine:e}, ratio {ratio:.3}");
        // Second-order central differences: 4x per halving, within 15% (higher-order terms at
        // 16 cells per wavelength).
        assert!((3.4..4.6).contains(&ratio), "{boundary:?}: errors {coarse:e} {fine:e}, ratio {ratio}");
    }
}

#[test]
fn channel_flow_between_walls_reaches_the_poiseuille_profile() {
    // u(z) = (f Re / 2) z (Lz - z) solves (1/Re) u'' = -f with u = 0 on the walls. Central
    // differences are exact for a quadratic, and the no-slip ghost u(-dx/2) = -u(dx/2) is exact
    // for it up to a constant: the discrete steady state is the parabola plus f Re dx^2 / 8
    // exactly (a second-order error, 1/256 of the peak here).
    let (nz, dx) = (16, 1.0 / 16.0);
    let grid = Grid::new([4, 4, nz], [4.0 * dx, 4.0 * dx, 1.0], Boundary::Wall);
    let (re, force) = (1.0, 2.0);
    let parameters = FluidParameters { reynolds: re, dt: 0.01, body_force: [force, 0.0, 0.0] };
    let mut solver = FluidSolver::new(&grid, parameters);
    let mut state = FluidState::initial(&grid, InitialFlow::Rest);
    let forcing = VectorField::zeros(&grid);
    // Slowest mode decays as exp(-pi^2 t / Re): t = 4 leaves e^-39 of the start.
    for _ in 0..400 {
        solver.advance(&mut state, &forcing);
    }
    let u = &state.velocity.components[0];
    let mut worst: f64 = 0.0;
    for k in 0..nz {
        let z = (k as f64 + 0.5) * dx;
        let exact = 0.5 * force * re * z * (1.0 - z) + force * re * dx * dx / 8.0;
        for j in 0..4 {
            for i in 0..4 {
                worst = worst.max((u.data[u.index(i, j, k)] - exact).abs() / 0.125 / force);
            }
        }
    }
    // Round-off and the e^-39 remnant of the start only.
    assert!(worst < 1e-9, "relative deviation from the discrete Poiseuille profile {worst:e}");
}
