//! The implicit particle-fluid coupling (`forcing.coupling = "implicit"`): lambda^{n+1},
//! U^{n+1} and omega^{n+1} found together with the fluid step, so that the fluid inside every
//! body moves with U + omega x r + u_a at the end of the step whatever the viscous number
//! dt/(Re dx^2).
//!
//! Why: the paper's explicit scheme (Eqs. 25-28) reads U^{n+1} from u*, a fluid step in which
//! the fictitious fluid was free. When the viscous number is large (5 at the paper's a/dx = 5,
//! Re = 0.01, dt = 0.002) that step diffuses the body's motion into its surroundings and the
//! explicit update recovers it only over thousands of steps: a squirmer swam 25% slow at t = 0.2
//! and 10% slow at t = 20 (docs/validation.md, "Particle-fluid coupling").
//!
//! How: the fluid step is affine in the body force (`FluidSolver::respond`), so the coupled
//! problem of a step is the fixed point of the paper's own particle sub-problem applied to the
//! step's result: from a pair (u_k, lambda_k), with u_k the fluid step forced by lambda_k,
//! Eqs. (25)-(26) give U, omega and Eq. (27) gives lambda_{k+1} = lambda_k + (U + omega x r +
//! u_a - u_k)/dt; u_{k+1} = u_k + respond(spread(lambda_{k+1} - lambda_k)) is divergence free
//! and obeys the fluid equations, unlike Eq. (28). The fixed point meets the constraint, the
//! force and torque balance of every body (Eqs. 23-24) and the fluid step at once. Plain
//! iteration converges slowly for the same reason the explicit scheme does, so the iterates are
//! combined by Anderson acceleration (Walker & Ni, SIAM J. Numer. Anal. 49, 1715, 2011; for
//! linear problems it is equivalent to GMRES), over a short history, in the inner product
//! weighted by the points' volumes. The iteration stops when the largest mismatch at any point
//! is below `forcing.tolerance`, or after `forcing.max_iterations`.
//!
//! The caller then runs the paper's particle sub-problem on (u_K, lambda_K): Eqs. (25)-(26),
//! the collision sub-steps, Eqs. (27)-(28) for what is left (the residual and the collision
//! impulses). With no iterations this is the explicit scheme exactly.
//!
//! Status (docs/validation.md, "Particle-fluid coupling"): at viscous number 5 and a/dx 5 the
//! point constraint is ill-conditioned (30 iterations leave a mismatch of about 0.03 U0), so
//! the default stays the explicit scheme until a preconditioner for each body's surface-layer
//! modes makes a few iterations enough.
//!
//! Determinism: every inner product is a sum in point order over bodies in order; the small
//! least-squares problem is solved by the same arithmetic on every machine.

use rayon::prelude::*;

use crate::fluid::{FluidSolver, FluidState};
use crate::geometry::{Vector, scale, sub};
use crate::grid::{Grid, VectorField};
use crate::particles::forcing::{self, ForcingParameters, PointSamples};
use crate::particles::{Body, delta};
use crate::rigid_motion;

/// Settings of the implicit coupling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingSettings {
    /// Largest point mismatch that ends the iteration (a velocity).
    pub tolerance: f64,
    pub max_iterations: u32,
}

/// What the iteration of one step did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CouplingReport {
    /// Fluid responses computed (each about one fluid solve).
    pub iterations: u32,
    /// Largest point mismatch |U + omega x r + u_a - u| left, a velocity.
    pub residual: f64,
}

/// Previous iterates kept by the Anderson acceleration.
const HISTORY: usize = 10;

/// Iterate u (in `fluid.velocity`, with p), and every body's lambda, to the coupled solution of
/// the step, starting from the fluid step forced by lambda^n (on the solver's grid). `scratch`
/// is overwritten.
pub fn solve_implicit(
    fluid_solver: &mut FluidSolver,
    fluid: &mut FluidState,
    bodies: &mut [Body],
    samples: &[PointSamples],
    parameters: &ForcingParameters,
    settings: &CouplingSettings,
    scratch: &mut VectorField,
) -> CouplingReport {
    // A copy of the few numbers of the grid: the solver itself is borrowed mutably below.
    let grid = &fluid_solver.grid.clone();
    let weights: Vec<f64> = bodies.iter().flat_map(|body| body.points.volumes.iter().copied()).collect();
    let mut acceleration = Anderson::new(weights);
    let mut report = CouplingReport::default();
    loop {
        let increments = point_increments(grid, &fluid.velocity, bodies, samples, parameters);
        report.residual =
            increments.iter().flatten().flatten().fold(0.0, |max: f64, value| max.max(value.abs())) * parameters.dt;
        if report.residual <= settings.tolerance
            || report.iterations >= settings.max_iterations
            || !report.residual.is_finite()
        {
            return report;
        }
        let lambda: Vec<f64> = bodies.iter().flat_map(|body| body.lambda.iter().flatten().copied()).collect();
        let residual: Vec<f64> = increments.iter().flatten().flatten().copied().collect();
        let next = acceleration.next(&lambda, &residual);
        // lambda_{k+1} - lambda_k, point by point, and the fluid's response to it.
        let mut offset = 0;
        let mut changes = Vec::with_capacity(bodies.len());
        for body in bodies.iter_mut() {
            let change: Vec<Vector> = (0..body.lambda.len())
                .map(|l| {
                    let at = offset + 3 * l;
                    let new = [next[at], next[at + 1], next[at + 2]];
                    let change = sub(new, body.lambda[l]);
                    body.lambda[l] = new;
                    change
                })
                .collect();
            offset += 3 * body.lambda.len();
            changes.push(change);
        }
        for component in &mut scratch.components {
            component.fill(0.0);
        }
        for ((body, sample), change) in bodies.iter().zip(samples).zip(&changes) {
            for (l, value) in change.iter().enumerate() {
                delta::spread(grid, scratch, sample.positions[l], scale(*value, body.points.volumes[l]));
            }
        }
        fluid_solver.respond(fluid, scratch);
        report.iterations += 1;
    }
}

/// (U + omega x r + u_a - u)/dt at every point, U and omega from Eqs. (25)-(26) on the current
/// u and lambda: the residual of the coupled problem, and the step of plain iteration.
fn point_increments(
    grid: &Grid,
    velocity: &VectorField,
    bodies: &[Body],
    samples: &[PointSamples],
    parameters: &ForcingParameters,
) -> Vec<Vec<Vector>> {
    bodies
        .par_iter()
        .zip(samples)
        .map(|(body, sample)| {
            let rigid = rigid_motion::rigid_velocities(grid, velocity, body, sample, parameters);
            forcing::constraint_increments(grid, velocity, sample, rigid, parameters.dt)
        })
        .collect()
}

/// Anderson acceleration of the fixed-point iteration x -> x + f(x) (type II, mixing 1): the
/// next iterate is x_k + f_k less the combination of the last differences of x and f that
/// minimizes the weighted norm of the extrapolated residual.
struct Anderson {
    weights: Vec<f64>,
    previous: Option<(Vec<f64>, Vec<f64>)>,
    /// (x_{i+1} - x_i, f_{i+1} - f_i), oldest first.
    differences: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Anderson {
    fn new(weights: Vec<f64>) -> Self {
        Self { weights, previous: None, differences: Vec::new() }
    }

    /// Weighted inner product over the points (three components each), in point order.
    fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        let mut sum = 0.0;
        for (p, weight) in self.weights.iter().enumerate() {
            let at = 3 * p;
            sum += weight * (a[at] * b[at] + a[at + 1] * b[at + 1] + a[at + 2] * b[at + 2]);
        }
        sum
    }

    fn next(&mut self, x: &[f64], f: &[f64]) -> Vec<f64> {
        if let Some((x_before, f_before)) = self.previous.take() {
            let dx: Vec<f64> = x.iter().zip(&x_before).map(|(a, b)| a - b).collect();
            let df: Vec<f64> = f.iter().zip(&f_before).map(|(a, b)| a - b).collect();
            if self.differences.len() == HISTORY {
                self.differences.remove(0);
            }
            self.differences.push((dx, df));
        }
        self.previous = Some((x.to_vec(), f.to_vec()));
        let mut next: Vec<f64> = x.iter().zip(f).map(|(a, b)| a + b).collect();
        let m = self.differences.len();
        if m == 0 {
            return next;
        }
        // Normal equations of min |f - sum_j gamma_j df_j|, regularized relative to their scale.
        let gram = nalgebra::DMatrix::from_fn(m, m, |i, j| self.dot(&self.differences[i].1, &self.differences[j].1));
        let rhs = nalgebra::DVector::from_fn(m, |i, _| self.dot(&self.differences[i].1, f));
        let scale_of = (0..m).map(|i| gram[(i, i)]).fold(0.0, f64::max);
        if scale_of <= 0.0 || !scale_of.is_finite() {
            return next;
        }
        let regularized = gram + nalgebra::DMatrix::identity(m, m) * (1e-12 * scale_of);
        let Some(gamma) = regularized.lu().solve(&rhs) else {
            return next;
        };
        for (j, (dx, df)) in self.differences.iter().enumerate() {
            let g = gamma[j];
            for ((value, a), b) in next.iter_mut().zip(dx).zip(df) {
                *value -= g * (a + b);
            }
        }
        next
    }
}
