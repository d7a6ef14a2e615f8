//! The implicit particle-fluid coupling (`forcing.coupling = "implicit"`, the default):
//! lambda^{n+1}, U^{n+1} and omega^{n+1} found together with the fluid step, so that the fluid
//! inside every body moves with U + omega x r + u_a at the end of the step whatever the viscous
//! number dt/(Re dx^2).
//!
//! Why: the paper's explicit scheme (Eqs. 25-28) reads U^{n+1} from u*, a fluid step in which
//! the fictitious fluid was free. When the viscous number is large (5 at the paper's a/dx = 5,
//! Re = 0.01, dt = 0.002) that step diffuses the body's motion into its surroundings and the
//! explicit update recovers it only over thousands of steps: a squirmer swam 25% slow at t = 0.2
//! and 10% slow at t = 20 (docs/validation.md, "Particle-fluid coupling").
//!
//! How: the fluid step is affine in the body force (`FluidSolver::respond`), so the coupled
//! problem of a step is linear in the unknowns x = (lambda at every point, U and omega of every
//! body). Its equations: the constraint U + omega x r + u_a = u at every point, and the force
//! and torque balance of every body (Eqs. 23-24). Each iteration evaluates both residuals on the
//! current iterate, takes every body's Newton step with its point response
//! ([`response::PointResponse`]: exact for a lone body whose points sit at one sub-cell
//! position, and nearly so anywhere, with Roma's kernel), and combines the iterates by Anderson
//! acceleration (Walker & Ni, SIAM J. Numer. Anal. 49, 1715, 2011; for linear problems it is
//! equivalent to GMRES), which takes care of what the per-body steps neglect: the other bodies,
//! walls, the box. A body whose point set is too large for a response ([`response::MAX_POINTS`])
//! takes the paper's step instead: lambda += mismatch/dt, U and omega from Eqs. (25)-(26).
//! The iteration stops when the largest mismatch at any point is below `forcing.tolerance`, or
//! after `forcing.max_iterations`.
//!
//! One fluid response per iteration, where the iteration needs it: the change of lambda lives
//! on the planes the points' kernels reach, and the iteration reads u there only. So the step
//! is split ([`FluidSolver::advance_near`], [`FluidSolver::finish_step`]): the fluid step
//! leaves u* on those planes only; each iteration's response is computed on them
//! ([`FluidSolver::respond_near`]: the x and y transforms of the other planes skipped, and along
//! a periodic z the z stage replaced by convolutions over the planes near, `spectral::window`;
//! in a monolayer of a/dx 5 they are 15 planes of 256); and once the iteration ends, the step
//! is finished on every plane with lambda^n plus the step's whole change of lambda, so that u
//! on the other planes and p are transformed back once a step. The response is linear, so the
//! field is the one the iterations' responses would have made everywhere, to round-off.
//!
//! The iteration keeps what it learnt from one step to the next ([`History`]): the step's
//! problem differs from the last step's only by the bodies' small motion (U dt, a hundredth of a
//! cell at the paper's parameters), so the secant pairs of the last steps' iterations, the
//! Anderson acceleration's differences of iterates and of Newton steps, still describe it, and
//! the first iteration of a step takes the step that the earlier ones learnt (recycling a
//! Krylov space, in GMRES terms). At the paper's parameters a lone pusher then takes 1.54
//! iterations a step (3.98 when each step starts afresh) and a 24% monolayer 1.85 (4.96); the
//! history is part of the state, so a resumed run goes on bit for bit.
//!
//! The caller then runs the paper's particle sub-problem on (u_K, lambda_K): Eqs. (25)-(26),
//! the collision sub-steps, Eqs. (27)-(28) for what is left (the residual and the collision
//! impulses), which keeps momentum exact whatever the residual. With no iterations this is the
//! explicit scheme.
//!
//! Determinism: every inner product is a sum in point order over bodies in order; the small
//! dense problems are solved by the same arithmetic on every machine.

pub mod cholesky;
pub mod response;

use std::sync::Arc;

use rayon::prelude::*;

use crate::fluid::{FluidParameters, FluidSolver, FluidState};
use crate::geometry::{Vector, scale, sub};
use crate::grid::{Grid, Planes, VectorField};
use crate::particles::forcing::{self, ForcingParameters, PointSamples};
use crate::particles::{Body, PointSet, delta};
use crate::rigid_motion;
use response::PointResponse;

/// Settings of the implicit coupling, and every body's point response
/// ([`measure_responses`]).
#[derive(Debug, Clone, Copy)]
pub struct CouplingSettings<'a> {
    /// Largest point mismatch that ends the iteration (a velocity).
    pub tolerance: f64,
    pub max_iterations: u32,
    pub responses: &'a [Option<Arc<PointResponse>>],
}

/// What the iteration of one step did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CouplingReport {
    /// Fluid responses near the points computed ([`FluidSolver::respond_near`]).
    pub iterations: u32,
    /// Largest point mismatch |U + omega x r + u_a - u| left, a velocity.
    pub residual: f64,
}

/// Differences kept by the Anderson acceleration.
pub const HISTORY: usize = 10;

/// The Anderson acceleration's differences, kept between steps (module documentation): part of
/// the state, saved in checkpoints; empty before the first iteration and in the explicit
/// coupling.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct History {
    /// (x_{i+1} - x_i, f_{i+1} - f_i) of the unknowns of [`solve_implicit`] (lambda of every
    /// point, then U and omega of every body), oldest first, at most [`HISTORY`].
    pub differences: Vec<(Vec<f64>, Vec<f64>)>,
}

/// The number of unknowns of the coupled problem of `bodies`, the length of every vector of a
/// [`History`].
pub fn unknowns(bodies: &[Body]) -> usize {
    bodies.iter().map(|body| 3 * body.lambda.len() + 6).sum()
}

/// Every body's point response, measured once per distinct point set (all squirmers share
/// one); None for a set of more than [`response::MAX_POINTS`] points.
pub fn measure_responses(
    bodies: &[Body],
    kernel: delta::Kernel,
    dx: f64,
    parameters: &FluidParameters,
) -> Vec<Option<Arc<PointResponse>>> {
    let mut measured: Vec<(Arc<PointSet>, Option<Arc<PointResponse>>)> = Vec::new();
    bodies
        .iter()
        .map(|body| {
            if let Some((_, response)) = measured.iter().find(|(points, _)| Arc::ptr_eq(points, &body.points)) {
                return response.clone();
            }
            let response = (body.points.offsets.len() <= response::MAX_POINTS)
                .then(|| PointResponse::measure(&body.points, kernel, dx, parameters).map(Arc::new))
                .flatten();
            measured.push((body.points.clone(), response.clone()));
            response
        })
        .collect()
}

/// Iterate u on the planes `near` (`delta::reached_planes` of the points; in `fluid.velocity`)
/// and every body's lambda to the coupled solution of the step, starting from the fluid step
/// forced by lambda^n ([`FluidSolver::advance_near`], on the solver's grid), with the
/// differences the earlier steps learnt (`history`, updated). Leaves in `change` the spread
/// change of lambda over the step (zero off `near`), for [`FluidSolver::finish_step`].
#[allow(clippy::too_many_arguments)]
pub fn solve_implicit(
    fluid_solver: &mut FluidSolver,
    fluid: &mut FluidState,
    bodies: &mut [Body],
    samples: &[PointSamples],
    near: &[bool],
    parameters: &ForcingParameters,
    settings: &CouplingSettings,
    history: &mut History,
    change: &mut VectorField,
) -> CouplingReport {
    // A copy of the few numbers of the grid: the solver itself is borrowed mutably below.
    let grid = &fluid_solver.grid.clone();
    let (dt, kernel) = (parameters.dt, parameters.kernel);
    // The unknowns: lambda of every point, then (U, omega) of every body. The weights make the
    // inner product a kinetic energy: lambda dt is a velocity over dV, U over V, omega over J.
    let mut weights: Vec<f64> =
        bodies.iter().flat_map(|body| body.points.volumes.iter().flat_map(|v| [v * dt * dt; 3])).collect();
    for body in bodies.iter() {
        let spin = (body.points.inertia[0][0] + body.points.inertia[1][1] + body.points.inertia[2][2]) / 3.0;
        weights.extend([body.points.volume; 3]);
        weights.extend([spin; 3]);
    }
    // u at every point, interpolated once per iteration (gathered on every rank when split).
    let mut sampled = forcing::velocities_at_points(grid, kernel, &fluid.velocity, samples, |_| false);
    let mut rigid: Vec<(Vector, Vector)> = bodies
        .par_iter()
        .zip(samples)
        .zip(&sampled)
        .map(|((body, sample), sampled)| rigid_motion::rigid_velocities(body, sample, sampled, parameters))
        .collect();
    let mut learnt = std::mem::take(&mut history.differences);
    learnt.retain(|(dx, df)| dx.len() == weights.len() && df.len() == weights.len());
    let mut acceleration = Anderson { weights, previous: None, differences: learnt };
    let mut report = CouplingReport::default();
    let lambda_of_the_step: Vec<f64> = bodies.iter().flat_map(|body| body.lambda.iter().flatten().copied()).collect();
    loop {
        // U + omega x r + u_a - u at every point (a velocity).
        let mismatches: Vec<Vec<Vector>> = samples
            .par_iter()
            .zip(&rigid)
            .zip(&sampled)
            .map(|((sample, motion), sampled)| {
                forcing::constraint_increments(sample, sampled, *motion, dt)
                    .into_iter()
                    .map(|increment| scale(increment, dt))
                    .collect()
            })
            .collect();
        report.residual = mismatches.iter().flatten().flatten().fold(0.0, |max: f64, value| max.max(value.abs()));
        if report.residual <= settings.tolerance
            || report.iterations >= settings.max_iterations
            || !report.residual.is_finite()
        {
            break;
        }
        let steps: Vec<response::NewtonStep> = bodies
            .par_iter()
            .zip(samples)
            .zip(&rigid)
            .zip(&mismatches)
            .zip(settings.responses)
            .zip(&sampled)
            .map(|(((((body, sample), motion), mismatch), response), sampled)| match response {
                Some(response) => {
                    let unbalanced = rigid_motion::unbalanced_loads(body, sample, *motion, parameters);
                    response.newton_step(body, mismatch, unbalanced, dt)
                }
                None => {
                    let (velocity, angular_velocity) =
                        rigid_motion::rigid_velocities(body, sample, sampled, parameters);
                    response::NewtonStep {
                        lambda: mismatch.iter().map(|m| scale(*m, 1.0 / dt)).collect(),
                        velocity: sub(velocity, motion.0),
                        angular_velocity: sub(angular_velocity, motion.1),
                    }
                }
            })
            .collect();
        let mut x: Vec<f64> = bodies.iter().flat_map(|body| body.lambda.iter().flatten().copied()).collect();
        x.extend(rigid.iter().flat_map(|(u, w)| u.iter().chain(w).copied()));
        let mut f: Vec<f64> = steps.iter().flat_map(|step| step.lambda.iter().flatten().copied()).collect();
        f.extend(steps.iter().flat_map(|step| step.velocity.iter().chain(&step.angular_velocity).copied()));
        let next = acceleration.next(&x, &f);
        // lambda_{k+1} - lambda_k (lambda_k: the first part of x), spread, and the fluid's
        // response to it near the points.
        let mut offset = 0;
        for body in bodies.iter_mut() {
            for (l, lambda) in body.lambda.iter_mut().enumerate() {
                let at = offset + 3 * l;
                *lambda = [next[at], next[at + 1], next[at + 2]];
            }
            offset += 3 * body.lambda.len();
        }
        for motion in rigid.iter_mut() {
            let value = |i: usize| [next[offset + i], next[offset + i + 1], next[offset + i + 2]];
            *motion = (value(0), value(3));
            offset += 6;
        }
        spread_lambda_change(grid, kernel, bodies, samples, &x, near, change);
        fluid_solver.respond_near(fluid, change, near);
        sampled = forcing::velocities_at_points(grid, kernel, &fluid.velocity, samples, |_| false);
        report.iterations += 1;
    }
    history.differences = acceleration.differences;
    spread_lambda_change(grid, kernel, bodies, samples, &lambda_of_the_step, near, change);
    report
}

/// Spread every point's lambda less its value in `before` (three numbers a point, bodies and
/// points in order: the layout of the unknowns, whose first part it is), times its volume, into
/// `change`, which is zeroed first on this rank's planes of those `near` marks (every plane of
/// the grid the points' kernels reach; the other planes are left as they are, unread by the
/// response near).
fn spread_lambda_change(
    grid: &Grid,
    kernel: delta::Kernel,
    bodies: &[Body],
    samples: &[PointSamples],
    before: &[f64],
    near: &[bool],
    change: &mut VectorField,
) {
    let near = grid.pencils.own_planes_of(near);
    for component in &mut change.components {
        let plane_len = component.plane_len();
        for (plane, values) in component.data.chunks_mut(plane_len).enumerate() {
            if Planes::Marked(near).contains(plane) {
                values.fill(0.0);
            }
        }
    }
    let mut old = before.chunks_exact(3);
    let mut spreads = Vec::new();
    for (body, sample) in bodies.iter().zip(samples) {
        for (l, lambda) in body.lambda.iter().enumerate() {
            let old = old.next().expect("a value of lambda before for every point");
            let amount = scale(sub(*lambda, [old[0], old[1], old[2]]), body.points.volumes[l]);
            spreads.push((sample.positions[l], amount));
        }
    }
    delta::spread_points(grid, kernel, change, &spreads);
}

/// Anderson acceleration of the fixed-point iteration x -> x + f(x) (type II, mixing 1): the
/// next iterate is x_k + f_k less the combination of the last differences of x and f that
/// minimizes the weighted norm of the extrapolated residual.
struct Anderson {
    weights: Vec<f64>,
    /// The last iterate and its step, within this step's iteration.
    previous: Option<(Vec<f64>, Vec<f64>)>,
    /// (x_{i+1} - x_i, f_{i+1} - f_i), oldest first, from this step and the earlier ones.
    differences: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Anderson {
    /// Weighted inner product, in order.
    fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        let mut sum = 0.0;
        for ((weight, x), y) in self.weights.iter().zip(a).zip(b) {
            sum += weight * x * y;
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
