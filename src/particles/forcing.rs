//! The particle sub-problem of the direct-forcing fictitious domain method (paper Sec. II C,
//! Eqs. 21-28), as the paper writes it:
//!
//! - [`spread_lambda`]: lambda^n of every collocation point onto the grid, the body-force
//!   field of the fluid step (Eq. 16/18).
//! - [`sample_points`]: the points' lab positions, lever arms r and active velocities u_a at the
//!   start of the particle sub-problem.
//! - (`crate::rigid_motion`: U^{n+1} and omega^{n+1} of every body from Eqs. (25)-(26), all
//!   right-hand sides known: the predicted velocity interpolated at the points.)
//! - [`correct_velocity`]: lambda^{n+1} at every point (Eq. 27), u^{n+1} = u* + dt (lambda^{n+1} -
//!   lambda^n) spread to the grid (Eq. 28), and the hydrodynamic loads F_H, T_H (Eqs. 10-11).
//!
//! "Predicted velocity" and "lambda^n" are u* and lambda^n in the paper's explicit scheme; the
//! implicit coupling (`crate::coupling`) first iterates both to a pair that already meets the
//! rigid-body constraint, and then calls the same functions.
//!
//! Between the last two, the collision sub-steps add F_C to the velocities and move the bodies
//! (Eq. 29). Gathers run in parallel per body; every scatter onto the grid runs in one fixed
//! order (bodies in order, points in order), so the grid is bitwise independent of threads.

use rayon::prelude::*;

use crate::grid::{Grid, VectorField};

use super::squirmer::{ActiveStretch, SquirmerModel};
use super::{Body, BodyKind, delta};
use crate::geometry::{Vector, add, cross, multiply, rotate, scale, solve_linear, sub};

/// Parameters of the particle sub-problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcingParameters {
    pub dt: f64,
    /// Fr g/|g| of Eq. (15).
    pub gravity: Vector,
    pub squirmer: SquirmerModel,
    pub kernel: delta::Kernel,
    /// u_a's modes are evaluated at lever arm r times these factors (1 in the paper's scheme;
    /// see `crate::particles::Discretization::active_stretch`).
    pub active_stretch: ActiveStretch,
}

/// The collocation points of one body at the start of the particle sub-problem, and its
/// velocities U^n, omega^n: what Eqs. (25)-(28) read while the body does not move.
#[derive(Debug, Clone)]
pub struct PointSamples {
    /// Lab positions of the points.
    pub positions: Vec<Vector>,
    /// Lab-frame lever arms r of the points.
    pub arms: Vec<Vector>,
    /// u_a at each point, less its rigid-body part (see [`sample_points`]).
    pub active: Vec<Vector>,
    pub velocity_before: Vector,
    pub angular_velocity_before: Vector,
}

impl PointSamples {
    /// U + omega x r + u_a at point `l`: the velocity Eq. (27) imposes there.
    fn target(&self, l: usize, velocity: Vector, angular_velocity: Vector) -> Vector {
        add(add(velocity, cross(angular_velocity, self.arms[l])), self.active[l])
    }
}

fn point_arms(body: &Body) -> Vec<Vector> {
    body.points.offsets.iter().map(|offset| rotate(body.rigid.quaternion, *offset)).collect()
}

/// Spread lambda^n dV of every point onto `forcing` (zeroed first), in fixed order.
pub fn spread_lambda(grid: &Grid, kernel: delta::Kernel, bodies: &[Body], forcing: &mut VectorField) {
    for component in &mut forcing.components {
        component.fill(0.0);
    }
    let spreads: Vec<(Vector, Vector)> = bodies
        .iter()
        .flat_map(|body| {
            let points = point_arms(body).into_iter().zip(body.lambda.iter().zip(&body.points.volumes));
            points.map(|(arm, (lambda, volume))| (add(body.rigid.position, arm), scale(*lambda, *volume)))
        })
        .collect();
    delta::spread_points(grid, kernel, forcing, &spreads);
}

/// The points of every body. The active field u_a of Eq. (3) carries no net force or torque
/// in the continuum; on the points its volume-weighted sums are small but not zero (they fall
/// with resolution, docs/validation.md). Its rigid-body part a + b x r, the least-squares fit
/// over the points, is removed, so that the discrete u_a carries exactly none: otherwise it
/// turns and pushes a lone neutral squirmer sideways, and what it adds to U is only relabelled
/// as swimming.
pub fn sample_points(bodies: &[Body], parameters: &ForcingParameters) -> Vec<PointSamples> {
    bodies
        .par_iter()
        .map(|body| {
            let arms = point_arms(body);
            let positions: Vec<Vector> = arms.iter().map(|arm| add(body.rigid.position, *arm)).collect();
            let active = match body.kind {
                BodyKind::Squirmer => {
                    let orientation = body.orientation();
                    let raw: Vec<Vector> = arms
                        .iter()
                        .map(|arm| {
                            parameters.squirmer.stretched_active_velocity(*arm, orientation, parameters.active_stretch)
                        })
                        .collect();
                    without_rigid_part(body, &arms, raw)
                }
                BodyKind::Obstacle { .. } => vec![[0.0; 3]; arms.len()],
            };
            PointSamples {
                positions,
                arms,
                active,
                velocity_before: body.rigid.velocity,
                angular_velocity_before: body.rigid.angular_velocity,
            }
        })
        .collect()
}

/// `field` less a + b x r, where a and b make the volume-weighted sums of the result and of
/// r x the result vanish (the points' centroid is the body centre, see `PointSet::new`).
fn without_rigid_part(body: &Body, arms: &[Vector], field: Vec<Vector>) -> Vec<Vector> {
    let (total, moment) = weighted_sums(body, arms, &field);
    let translation = scale(total, 1.0 / body.points.volume);
    let rotation = solve_linear(body.inertia_lab(), moment);
    field.iter().zip(arms).map(|(value, arm)| sub(*value, add(translation, cross(rotation, *arm)))).collect()
}

/// Sum of v dV and of r x v dV over the points, in point order.
pub(crate) fn weighted_sums(body: &Body, arms: &[Vector], values: &[Vector]) -> (Vector, Vector) {
    let mut total = [0.0; 3];
    let mut moment = [0.0; 3];
    for ((value, arm), volume) in values.iter().zip(arms).zip(&body.points.volumes) {
        let weighted = scale(*value, *volume);
        total = add(total, weighted);
        moment = add(moment, cross(*arm, weighted));
    }
    (total, moment)
}

/// Eq. (27) without lambda: (U + omega x r + u_a - u)/dt at every point of a body, from u at
/// its points, `sampled` ([`velocities_at_points`]).
pub fn constraint_increments(
    sample: &PointSamples,
    sampled: &[Vector],
    rigid: (Vector, Vector),
    dt: f64,
) -> Vec<Vector> {
    (0..sample.arms.len()).map(|l| scale(sub(sample.target(l, rigid.0, rigid.1), sampled[l]), 1.0 / dt)).collect()
}

/// `velocity` interpolated at every point of every body of `samples` whose index `skip` does
/// not name (those get none), one list per body, on every rank (`delta::interpolate_points`:
/// one gather for all bodies on a split grid). Every rank calls it.
pub fn velocities_at_points(
    grid: &Grid,
    kernel: delta::Kernel,
    velocity: &VectorField,
    samples: &[PointSamples],
    skip: impl Fn(usize) -> bool,
) -> Vec<Vec<Vector>> {
    let wanted = |b: usize| if skip(b) { &[][..] } else { &samples[b].positions[..] };
    let positions: Vec<Vector> = (0..samples.len()).flat_map(|b| wanted(b).iter().copied()).collect();
    let mut values = delta::interpolate_points(grid, kernel, velocity, &positions).into_iter();
    (0..samples.len()).map(|b| values.by_ref().take(wanted(b).len()).collect()).collect()
}

/// Eqs. (27)-(28) and the loads of Eqs. (10)-(11): lambda^{n+1} at the sampled points from the
/// bodies' new velocities, u^{n+1} = u + dt (lambda^{n+1} - lambda) spread onto `velocity`,
/// F_H = V dU/dt - sum lambda^{n+1} dV, T_H = J domega/dt - sum r x lambda^{n+1} dV.
/// (The du_a/dt integrals of Eqs. 10-11 vanish: u_a carries no net force or torque.)
///
/// Every point of every body reads the same field (Eq. 27 as written: u* at all points); the
/// increments are spread afterwards in fixed order (on a split grid by every rank onto its own
/// nodes, `delta::spread`). `sweeps` > 1 repeats Eqs. (27)-(28) on the
/// corrected velocity with U and omega held, the multi-direct forcing of Breugem (2012);
/// `sweeps` = 1 is the paper's scheme.
pub fn correct_velocity(
    grid: &Grid,
    kernel: delta::Kernel,
    velocity: &mut VectorField,
    bodies: &mut [Body],
    samples: &[PointSamples],
    dt: f64,
    sweeps: u32,
) {
    for _ in 0..sweeps.max(1) {
        let sampled = velocities_at_points(grid, kernel, velocity, samples, |_| false);
        let increments: Vec<Vec<Vector>> = bodies
            .par_iter()
            .zip(samples)
            .zip(&sampled)
            .map(|((body, sample), sampled)| {
                constraint_increments(sample, sampled, (body.rigid.velocity, body.rigid.angular_velocity), dt)
            })
            .collect();
        // All increments were read from the same field; now Eq. (28), in fixed order.
        let mut spreads = Vec::new();
        for ((body, sample), increment) in bodies.iter_mut().zip(samples).zip(&increments) {
            for (l, change) in increment.iter().enumerate() {
                body.lambda[l] = add(body.lambda[l], *change);
                spreads.push((sample.positions[l], scale(*change, dt * body.points.volumes[l])));
            }
        }
        delta::spread_points(grid, kernel, velocity, &spreads);
    }
    for (body, sample) in bodies.iter_mut().zip(samples) {
        let (lambda_total, lambda_moment) = weighted_sums(body, &sample.arms, &body.lambda);
        let (velocity_new, omega_new) = (body.rigid.velocity, body.rigid.angular_velocity);
        let inertia = body.inertia_lab();
        let acceleration = scale(sub(velocity_new, sample.velocity_before), body.points.volume / dt);
        let angular_acceleration = scale(multiply(inertia, sub(omega_new, sample.angular_velocity_before)), 1.0 / dt);
        body.loads.force_hydro = sub(acceleration, lambda_total);
        body.loads.torque_hydro = sub(angular_acceleration, lambda_moment);
    }
}
