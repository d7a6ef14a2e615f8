//! The preconditioner of the implicit coupling: how one fluid step moves a body's own points
//! when forces act at its own points, measured once per point set.
//!
//! The direct-forcing update lambda += (U + omega x r + u_a - u)/dt assumes that a force
//! density lambda at a point changes the velocity there by dt lambda within the step. At a
//! viscous number dt/(Re dx^2) of order one or more that is far from true: a force diffuses into
//! the fluid around the body within the step and the pressure removes its normal part, so the
//! point keeps a third or less of it, and the modes that carry the surface traction keep about
//! a thousandth (docs/validation.md, "Particle-fluid coupling").
//!
//! The response is linear: u at the points = K W lambda, with W the points' volumes and K =
//! J R J^T, J the interpolation at the points, R the fluid step's response to a body force
//! (`FluidSolver::respond`; Helmholtz and projection are symmetric, so K is). On a periodic box
//! R is invariant under shifts by whole cells, so the response to a force, read elsewhere,
//! depends on the separation and on the force's sub-cell position only. K is assembled on a
//! small periodic box of the run's cell size, Reynolds number and time step from the responses
//! to one unit force per direction, read at every separation of two points of the body in its
//! reference orientation (six fluid responses, whatever the body's size), as the mean of a force
//! on a node and at a cell centre ([`PointResponse::measure`] says why), and factorized
//! ([`super::cholesky`]). The images of the small box, the other bodies, the walls and the
//! points' own sub-cell positions are neglected, which is what a preconditioner may neglect:
//! with Roma's kernel and points 1.5 dx apart, K moved by a fraction of a cell changes by 3% and
//! K0^-1 K1 has eigenvalues within 0.4-2.5, where the trilinear kernel's lie within 0.01-80
//! (the trilinear sum of the squared weights depends on the sub-cell position; Roma's does
//! not). A turned body uses the matrix turned with it (the fluid is isotropic).
//!
//! Until 2026-12-22 K was measured column by column, three fluid responses per point and
//! placement (6 N in all), which took minutes for 2000 points and left obstacles without a
//! response. Assembled, it is as good at the default tolerance (a lone pusher at a/dx 5: 4.4
//! iterations a step either way; the 24% monolayer at 64^3: 4.1 against 4.3), a little worse at
//! 1e-4 (7 against 4-5), and it keeps the mirror symmetry of an aligned swimmer's iterates to
//! 1e-8 instead of round-off; the paper's circular cylinder (2900 points) takes 4.5 iterations a
//! step with it and 19 without (docs/validation.md).
//!
//! Kallemov, Bhalla, Griffith & Donev (CAMCoS 11, 79, 2016) precondition the same saddle-point
//! problem with a dense mobility of each body; it is measured here with the solver's own step.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::cholesky::CholeskyFactor;
use crate::config::{Boundary, InitialFlow};
use crate::fluid::{FluidParameters, FluidSolver, FluidState};
use crate::geometry::{Vector, add, cross, rotate, rotate_inverse, scale, sub};
use crate::grid::{Grid, VectorField};
use crate::particles::{Body, Mobility, PointSet, delta};

/// Cells of free fluid between the body and the small box's faces, on each side.
const MARGIN_CELLS: usize = 8;

/// Point sets larger than this get no response (K holds (3 N)^2 numbers, 2.6 GB at 6000
/// points, and its factorization costs 9 N^3 multiply-adds: the paper's circular cylinder,
/// 2900 points, takes about a minute on 2 threads, assembly included): their bodies take the
/// plain direct-forcing step.
pub const MAX_POINTS: usize = 6000;

/// The factorized response of one point set, in the body frame.
#[derive(Debug, Clone)]
pub struct PointResponse {
    /// K = L L^T.
    factor: CholeskyFactor,
    /// K^-1 Pi, Pi the rigid motions (U, omega) -> U + omega x r at the points.
    inverse_rigid: DMatrix<f64>,
    /// Pi^T K^-1 Pi: the body's resistance within one step.
    resistance: DMatrix<f64>,
}

/// What one Newton step changes: lambda at every point and (U, omega) of the body, lab frame.
pub struct NewtonStep {
    pub lambda: Vec<Vector>,
    pub velocity: Vector,
    pub angular_velocity: Vector,
}

impl PointResponse {
    /// Measure the response of `points` (body frame, centred) to unit forces at themselves over
    /// one fluid step of `parameters` on cells of `dx`: the mean of the responses to forces on a
    /// node and at a cell centre, three fluid responses each (module doc). None if K is not
    /// positive definite (it always is in exact arithmetic).
    ///
    /// Why the mean: K moves with the points' positions within a cell, and a node and a cell
    /// centre are its extremes. Measured at a/dx 5 (193 points, 26^3 box, viscous number 5, K
    /// column by column), the eigenvalues of K_P^-1 K at two other sub-cell positions and for a
    /// body turned by 30 degrees lie within 0.10-10.2 with K_P measured on a node, 0.14-1.84 with
    /// the mean (the mean of all eight corners of the half cell: the same); in the 24% monolayer
    /// at 64^3 that cut the iterations from 10.8 to 4.3 per step (docs/validation.md).
    pub fn measure(points: &PointSet, kernel: delta::Kernel, dx: f64, parameters: &FluidParameters) -> Option<Self> {
        let reach = points.offsets.iter().flatten().fold(0.0, |max: f64, c| max.max(c.abs()));
        // Two points are at most 2 reach apart, so the force's nearest image is then
        // 2 MARGIN_CELLS away from the farther one, as the body's own images are.
        let cells = 2 * ((reach / dx).ceil() as usize + MARGIN_CELLS);
        let length = cells as f64 * dx;
        let grid = Grid::new([cells; 3], [length; 3], Boundary::Periodic);
        let mut solver = FluidSolver::new(&grid, FluidParameters { body_force: [0.0; 3], ..parameters.clone() });
        let n = 3 * points.offsets.len();
        let mut response = DMatrix::<f64>::zeros(n, n);
        for source in [0.5 * length, 0.5 * length + 0.5 * dx] {
            add_translated_response(&mut response, 0.5, &grid, &mut solver, kernel, &points.offsets, [source; 3]);
        }
        // The blocks off the diagonal are symmetric as assembled; each point's own 3 x 3 block
        // up to round-off: factorize the symmetric part.
        for block in (0..n).step_by(3) {
            for row in block..block + 3 {
                for column in row + 1..block + 3 {
                    let mean = 0.5 * (response[(row, column)] + response[(column, row)]);
                    response[(row, column)] = mean;
                    response[(column, row)] = mean;
                }
            }
        }
        let factor = CholeskyFactor::new(response)?;
        let rigid = DMatrix::from_fn(n, 6, |row, column| {
            let (l, d) = (row / 3, row % 3);
            if column < 3 {
                if d == column { 1.0 } else { 0.0 }
            } else {
                let mut omega = [0.0; 3];
                omega[column - 3] = 1.0;
                cross(omega, points.offsets[l])[d]
            }
        });
        let inverse_rigid = factor.solve_columns(&rigid);
        let resistance = rigid.transpose() * &inverse_rigid;
        Some(Self { factor, inverse_rigid, resistance })
    }

    /// The Newton step of the coupled problem of one body, were it alone with the response of
    /// this set: the lambda and (U, omega) changes that cancel the point mismatches `mismatch`
    /// (U + omega x r + u_a - u, lab frame) and the force and torque balance residuals
    /// `unbalanced` (Eqs. 23-24 as Sigma lambda dV + inertia, lab frame). With Y = (U, omega):
    /// (Pi^T K^-1 Pi + G) dY = -unbalanced - Pi^T K^-1 mismatch, G the inertia of the body less
    /// the fluid it displaces, per dt; then lambda dV = K^-1 (mismatch + Pi dY).
    pub fn newton_step(&self, body: &Body, mismatch: &[Vector], unbalanced: (Vector, Vector), dt: f64) -> NewtonStep {
        let q = body.rigid.quaternion;
        let turned = DVector::from_iterator(3 * mismatch.len(), mismatch.iter().flat_map(|m| rotate_inverse(q, *m)));
        let forces = self.factor.solve(&turned);
        let rigid_part = self.inverse_rigid.transpose() * &turned;
        let excess = (body.density_ratio - 1.0) / dt;
        let mut system = self.resistance.clone();
        let geometric = &body.points.inertia;
        for a in 0..3 {
            system[(a, a)] += excess * body.points.volume;
            for b in 0..3 {
                system[(3 + a, 3 + b)] += excess * geometric[a][b];
            }
        }
        let (force, torque) = (rotate_inverse(q, unbalanced.0), rotate_inverse(q, unbalanced.1));
        let rhs = DVector::from_fn(6, |i, _| -(if i < 3 { force[i] } else { torque[i - 3] }) - rigid_part[i]);
        // Held degrees of freedom (lab frame) keep their values: c . dY = 0 by a penalty far
        // stiffer than the system.
        let (held, held_angular): (&[Vector], &[Vector]) = match body.mobility {
            Mobility::Free => (&[], &[]),
            Mobility::InPlane => (&[[0.0, 0.0, 1.0]], &[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
            Mobility::Fixed => (&AXES, &AXES),
        };
        let stiff = 1e8 * (0..6).map(|i| system[(i, i)].abs()).fold(0.0, f64::max);
        for (axis, offset) in held.iter().map(|a| (a, 0)).chain(held_angular.iter().map(|a| (a, 3))) {
            let c = rotate_inverse(q, *axis);
            for a in 0..3 {
                for b in 0..3 {
                    system[(offset + a, offset + b)] += stiff * c[a] * c[b];
                }
            }
        }
        let change = system.lu().solve(&rhs).unwrap_or_else(|| DVector::zeros(6));
        let lambda_turned = forces + &self.inverse_rigid * &change;
        let lambda = (0..mismatch.len())
            .map(|l| {
                let value = [lambda_turned[3 * l], lambda_turned[3 * l + 1], lambda_turned[3 * l + 2]];
                scale(rotate(q, value), 1.0 / body.points.volumes[l])
            })
            .collect();
        NewtonStep {
            lambda,
            velocity: rotate(q, [change[0], change[1], change[2]]),
            angular_velocity: rotate(q, [change[3], change[4], change[5]]),
        }
    }
}

/// Add `weight` times u at the points `offsets` (body frame) per unit force at each of them over
/// one step of `solver` to `response`, assembled from the response to one unit force per
/// direction at `source`: the block for points i, j is that response read at `source + r_i -
/// r_j`. Exact on the periodic box for points at the sub-cell position of `source`; elsewhere it
/// neglects how the response moves with the sub-cell position of the force (3% with Roma's
/// kernel, module doc). Three fluid responses whatever the set's size, read for the blocks on and
/// below the diagonal only: R is symmetric, so the block (j, i) is the transpose of (i, j).
fn add_translated_response(
    response: &mut DMatrix<f64>,
    weight: f64,
    grid: &Grid,
    solver: &mut FluidSolver,
    kernel: delta::Kernel,
    offsets: &[Vector],
    source: Vector,
) {
    for c in 0..3 {
        let moved = unit_response(grid, solver, kernel, source, c);
        let columns: Vec<Vec<Vector>> = offsets
            .par_iter()
            .enumerate()
            .map(|(j, from)| {
                offsets[j..]
                    .iter()
                    .map(|at| delta::interpolate(grid, kernel, &moved.velocity, add(source, sub(*at, *from))))
                    .collect()
            })
            .collect();
        for (j, column) in columns.iter().enumerate() {
            for (i, moved) in (j..).zip(column) {
                for (d, value) in moved.iter().enumerate() {
                    response[(3 * i + d, 3 * j + c)] += weight * value;
                    if i != j {
                        response[(3 * j + c, 3 * i + d)] += weight * value;
                    }
                }
            }
        }
    }
}

/// The fluid, at rest before, after one step of `solver` forced by a unit force along `axis`
/// at `position`.
fn unit_response(
    grid: &Grid,
    solver: &mut FluidSolver,
    kernel: delta::Kernel,
    position: Vector,
    axis: usize,
) -> FluidState {
    let mut state = FluidState::initial(grid, InitialFlow::Rest);
    let mut forcing = VectorField::zeros(grid);
    let mut unit = [0.0; 3];
    unit[axis] = 1.0;
    delta::spread(grid, kernel, &mut forcing, position, unit);
    solver.respond(&mut state, &mut forcing);
    state
}

const AXES: [Vector; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

#[cfg(test)]
mod tests {
    use super::*;

    /// K measured column by column (three fluid responses per point): the reference.
    fn measured(grid: &Grid, solver: &mut FluidSolver, positions: &[Vector]) -> DMatrix<f64> {
        let n = 3 * positions.len();
        let mut response = DMatrix::<f64>::zeros(n, n);
        for (j, position) in positions.iter().enumerate() {
            for c in 0..3 {
                let moved = unit_response(grid, solver, delta::Kernel::Roma, *position, c);
                for (i, at) in positions.iter().enumerate() {
                    for (d, value) in
                        delta::interpolate(grid, delta::Kernel::Roma, &moved.velocity, *at).iter().enumerate()
                    {
                        response[(3 * i + d, 3 * j + c)] = *value;
                    }
                }
            }
        }
        response
    }

    /// |assembled - measured| / |measured| (Frobenius) for `offsets` about the node `centre`.
    fn mismatch(offsets: &[Vector]) -> f64 {
        let grid = Grid::new([16; 3], [16.0; 3], Boundary::Periodic);
        // Viscous number dt/(Re dx^2) = 5, the paper's.
        let mut solver = FluidSolver::new(&grid, FluidParameters { reynolds: 0.01, dt: 0.05, body_force: [0.0; 3] });
        let centre = [8.0; 3];
        let positions: Vec<Vector> = offsets.iter().map(|r| add(centre, *r)).collect();
        let reference = measured(&grid, &mut solver, &positions);
        let n = 3 * offsets.len();
        let mut assembled = DMatrix::<f64>::zeros(n, n);
        add_translated_response(&mut assembled, 1.0, &grid, &mut solver, delta::Kernel::Roma, offsets, centre);
        (assembled - &reference).norm() / reference.norm()
    }

    /// The translation invariance the assembly rests on: for points that share the sub-cell
    /// position of the force (whole cells apart) the assembled K is the measured one to
    /// round-off, the blocks above the diagonal (the transposes) included; points scattered
    /// within their cells differ by the few percent the module doc names (measured: 1.1e-16
    /// and 2.2%).
    #[test]
    fn the_assembled_response_is_the_measured_one_for_points_whole_cells_apart() {
        let whole_cells = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, -2.0, 1.0], [-1.0, 1.0, -2.0], [3.0, 2.0, 0.0]];
        let on_nodes = mismatch(&whole_cells);
        assert!(on_nodes < 1e-12, "points whole cells apart: relative difference {on_nodes:e}");
        let scattered = [[0.0, 0.0, 0.0], [1.6, 0.3, -0.2], [-0.4, -1.7, 0.9], [-1.2, 0.8, -1.5], [2.3, 1.4, 0.45]];
        let off_nodes = mismatch(&scattered);
        eprintln!("relative difference: whole cells apart {on_nodes:.1e}, scattered {off_nodes:.3}");
        assert!(off_nodes > 1e-6 && off_nodes < 0.05, "scattered points: relative difference {off_nodes}");
    }
}
