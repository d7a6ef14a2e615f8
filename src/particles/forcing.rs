//! The particle sub-problem of the direct-forcing fictitious domain method (paper Sec. II C,
//! Eqs. 21-28), solved explicitly, without inner iterations:
//!
//! - [`spread_lambda`]: lambda^n of every collocation point onto the grid, the body-force
//!   field of the fluid step (Eq. 16/18).
//! - [`rigid_motion`]: U^{n+1} and omega^{n+1} of every body from Eqs. (25)-(26), all right-hand
//!   sides known (u* interpolated at the points).
//! - [`correct_velocity`]: lambda^{n+1} at every point (Eq. 27), u^{n+1} = u* + dt (lambda^{n+1} -
//!   lambda^n) spread to the grid (Eq. 28), and the hydrodynamic loads F_H, T_H (Eqs. 10-11).
//!
//! Between the last two, the collision sub-steps add F_C to the velocities and move the bodies
//! (Eq. 29). Gathers run in parallel per body; every scatter onto the grid runs in one fixed
//! order (bodies in order, points in order), so the grid is bitwise independent of threads.

use rayon::prelude::*;

use crate::grid::{Grid, VectorField};

use super::squirmer::SquirmerModel;
use super::{Body, BodyKind, Mobility, Vector, add, cross, delta, multiply, rotate, scale, sub};

/// Parameters of the particle sub-problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcingParameters {
    pub dt: f64,
    /// Fr g/|g| of Eq. (15).
    pub gravity: Vector,
    pub squirmer: SquirmerModel,
}

/// What Eqs. (25)-(26) saw of one body, kept for Eqs. (27)-(28) at the same points.
#[derive(Debug, Clone)]
pub struct PointSamples {
    /// Lab positions of the points when u* was sampled.
    pub positions: Vec<Vector>,
    /// Lab-frame lever arms r of the points.
    pub arms: Vec<Vector>,
    /// u_a at each point.
    pub active: Vec<Vector>,
    pub velocity_before: Vector,
    pub angular_velocity_before: Vector,
}

fn point_arms(body: &Body) -> Vec<Vector> {
    body.points.offsets.iter().map(|offset| rotate(body.rigid.quaternion, *offset)).collect()
}

/// Spread lambda^n dV of every point onto `forcing` (zeroed first), in fixed order.
pub fn spread_lambda(grid: &Grid, bodies: &[Body], forcing: &mut VectorField) {
    for component in &mut forcing.components {
        component.fill(0.0);
    }
    for body in bodies {
        for (arm, (lambda, volume)) in point_arms(body).iter().zip(body.lambda.iter().zip(&body.points.volumes)) {
            delta::spread(grid, forcing, add(body.rigid.position, *arm), scale(*lambda, *volume));
        }
    }
}

/// Eqs. (25)-(26): new U and omega of every body from u* (in `velocity`), written into the
/// bodies. Returns the point samples that Eq. (27) reuses.
pub fn rigid_motion(
    grid: &Grid,
    velocity: &VectorField,
    bodies: &mut [Body],
    parameters: &ForcingParameters,
) -> Vec<PointSamples> {
    let dt = parameters.dt;
    bodies
        .par_iter_mut()
        .map(|body| {
            let arms = point_arms(body);
            let orientation = body.orientation();
            let positions: Vec<Vector> = arms.iter().map(|arm| add(body.rigid.position, *arm)).collect();
            let active: Vec<Vector> = match body.kind {
                BodyKind::Squirmer => {
                    arms.iter().map(|arm| parameters.squirmer.active_velocity(*arm, orientation)).collect()
                }
                BodyKind::Obstacle { .. } => vec![[0.0; 3]; arms.len()],
            };
            let relative_velocity: Vec<Vector> = positions
                .iter()
                .zip(&active)
                .map(|(point, ua)| sub(delta::interpolate(grid, velocity, *point), *ua))
                .collect();
            // Sum over the points of ((u* - u_a)/dt - lambda^n) dV and of r x (...) dV.
            let mut momentum = [0.0; 3];
            let mut angular = [0.0; 3];
            for l in 0..arms.len() {
                let density = sub(scale(relative_velocity[l], 1.0 / dt), body.lambda[l]);
                let weighted = scale(density, body.points.volumes[l]);
                momentum = add(momentum, weighted);
                angular = add(angular, cross(arms[l], weighted));
            }
            let samples = PointSamples {
                positions,
                arms,
                active,
                velocity_before: body.rigid.velocity,
                angular_velocity_before: body.rigid.angular_velocity,
            };
            let rho = body.density_ratio;
            let volume = body.points.volume;
            let rigid = &mut body.rigid;
            match body.mobility {
                Mobility::Fixed => {
                    rigid.velocity = [0.0; 3];
                    rigid.angular_velocity = body.spin;
                }
                mobility => {
                    // Eq. (25).
                    let carried = scale(add(scale(rigid.velocity, 1.0 / dt), parameters.gravity), (rho - 1.0) * volume);
                    rigid.velocity = scale(add(carried, momentum), dt / (rho * volume));
                    // Eq. (26), lab frame.
                    let inertia = body.inertia_lab();
                    let omega = body.rigid.angular_velocity;
                    let spin = multiply(inertia, omega);
                    let carried = scale(sub(scale(spin, 1.0 / dt), cross(omega, spin)), rho - 1.0);
                    // rho J omega^{n+1} = dt (carried + angular): the response to that impulse.
                    body.rigid.angular_velocity = body.angular_response(scale(add(carried, angular), dt));
                    if mobility == Mobility::InPlane {
                        body.rigid.velocity[2] = 0.0;
                    }
                }
            }
            samples
        })
        .collect()
}

/// Eqs. (27)-(28) and the loads of Eqs. (10)-(11): lambda^{n+1} at the sampled points from the
/// bodies' new velocities, u^{n+1} = u* + dt (lambda^{n+1} - lambda^n) spread onto `velocity`,
/// F_H = V dU/dt - sum lambda^{n+1} dV, T_H = J domega/dt - sum r x lambda^{n+1} dV.
/// (The du_a/dt integrals of Eqs. 10-11 vanish: u_a carries no net force or torque.)
///
/// Bodies are corrected one after the other, each reading the field the bodies before it left
/// (identical to Eq. 27 wherever kernels do not overlap). `sweeps` > 1 repeats Eqs. (27)-(28) on
/// the corrected velocity with U and omega held, the multi-direct forcing of Breugem (2012);
/// `sweeps` = 1 is the paper's scheme.
pub fn correct_velocity(
    grid: &Grid,
    velocity: &mut VectorField,
    bodies: &mut [Body],
    samples: &[PointSamples],
    dt: f64,
    sweeps: u32,
) {
    for _ in 0..sweeps.max(1) {
        for (body, sample) in bodies.iter_mut().zip(samples) {
            // Each body reads the field as the bodies before it in this sweep left it (a
            // Gauss-Seidel order over bodies). Where kernels do not overlap this is exactly u*
            // of Eq. (27); where two bodies share grid nodes it keeps them from correcting the
            // same mismatch twice, which otherwise drives nearly touching bodies together.
            let (velocity_new, omega_new) = (body.rigid.velocity, body.rigid.angular_velocity);
            for l in 0..sample.arms.len() {
                let sampled = delta::interpolate(grid, velocity, sample.positions[l]);
                // Eq. (27): lambda^{n+1} - lambda^n = (U + omega x r + u_a - u*) / dt.
                let target = add(add(velocity_new, cross(omega_new, sample.arms[l])), sample.active[l]);
                let increment = scale(sub(target, sampled), 1.0 / dt);
                body.lambda[l] = add(body.lambda[l], increment);
                // Eq. (28).
                delta::spread(grid, velocity, sample.positions[l], scale(increment, dt * body.points.volumes[l]));
            }
        }
    }
    for (body, sample) in bodies.iter_mut().zip(samples) {
        let mut lambda_total = [0.0; 3];
        let mut lambda_moment = [0.0; 3];
        for l in 0..sample.arms.len() {
            let weighted = scale(body.lambda[l], body.points.volumes[l]);
            lambda_total = add(lambda_total, weighted);
            lambda_moment = add(lambda_moment, cross(sample.arms[l], weighted));
        }
        let (velocity_new, omega_new) = (body.rigid.velocity, body.rigid.angular_velocity);
        let inertia = body.inertia_lab();
        let acceleration = scale(sub(velocity_new, sample.velocity_before), body.points.volume / dt);
        let angular_acceleration = scale(multiply(inertia, sub(omega_new, sample.angular_velocity_before)), 1.0 / dt);
        body.loads.force_hydro = sub(acceleration, lambda_total);
        body.loads.torque_hydro = sub(angular_acceleration, lambda_moment);
    }
}
