//! Rigid-body time integration of one fluid step (paper Sec. II C), in the order of the step:
//!
//! 1. [`update_velocities`]: U^{n+1}, omega^{n+1} of every body from Eqs. (25)-(26), the
//!    predicted velocity interpolated at its collocation points;
//! 2. [`collision_substeps`]: S sub-steps, each adding the impulse of the collision forces of
//!    Eq. (4) (`crate::collisions`) to the velocities and then moving every body with Eq. (29),
//!    X += (dt/S) U and the orientation turned by (dt/S) omega.
//!
//! [`unbalanced_loads`] is the residual of the same force and torque balance for a given U,
//! omega, which the implicit coupling (`crate::coupling`) drives to zero.
//!
//! A fixed body keeps its place and turns at its prescribed spin; an in-plane body keeps U_z = 0.

use rayon::prelude::*;

use crate::collisions::{self, CollisionModel};
use crate::geometry::{Vector, add, cross, integrate_rotation, multiply, scale, sub};
use crate::grid::{Grid, VectorField};
use crate::particles::forcing::{self, ForcingParameters, PointSamples, weighted_sums};
use crate::particles::{Body, Mobility};

/// Eqs. (25)-(26) for one body: U^{n+1}, omega^{n+1} from the predicted velocity at its points,
/// `sampled` (`forcing::velocities_at_points`; none needed for a fixed body), and the body's
/// current lambda (lambda^n in the paper), with U^n, omega^n from `sample`.
pub fn rigid_velocities(
    body: &Body,
    sample: &PointSamples,
    sampled: &[Vector],
    parameters: &ForcingParameters,
) -> (Vector, Vector) {
    if body.mobility == Mobility::Fixed {
        return ([0.0; 3], body.spin);
    }
    let dt = parameters.dt;
    // ((u - u_a)/dt - lambda) dV at each point; its sum and moment.
    let densities: Vec<Vector> = (0..sample.arms.len())
        .map(|l| {
            let relative = sub(sampled[l], sample.active[l]);
            sub(scale(relative, 1.0 / dt), body.lambda[l])
        })
        .collect();
    let (momentum, angular) = weighted_sums(body, &sample.arms, &densities);
    let rho = body.density_ratio;
    let volume = body.points.volume;
    // Eq. (25).
    let carried = scale(add(scale(sample.velocity_before, 1.0 / dt), parameters.gravity), (rho - 1.0) * volume);
    let mut new_velocity = scale(add(carried, momentum), dt / (rho * volume));
    // Eq. (26), lab frame.
    let omega = sample.angular_velocity_before;
    let spin = multiply(body.inertia_lab(), omega);
    let carried = scale(sub(scale(spin, 1.0 / dt), cross(omega, spin)), rho - 1.0);
    // rho J omega^{n+1} = dt (carried + angular): the response to that impulse.
    let new_angular_velocity = body.angular_response(scale(add(carried, angular), dt));
    if body.mobility == Mobility::InPlane {
        new_velocity[2] = 0.0;
    }
    (new_velocity, new_angular_velocity)
}

/// What the force and torque balance of Eqs. (23)-(24) leaves over for the motion `rigid` =
/// (U^{n+1}, omega^{n+1}) with the body's current lambda: Sigma lambda dV + (rho_r - 1) V
/// ((U^{n+1} - U^n)/dt - Fr g/|g|) and Sigma r x lambda dV + (rho_r - 1) [J (omega^{n+1} -
/// omega^n)/dt + omega^n x J omega^n]; both vanish for the coupled solution.
pub fn unbalanced_loads(
    body: &Body,
    sample: &PointSamples,
    rigid: (Vector, Vector),
    parameters: &ForcingParameters,
) -> (Vector, Vector) {
    let (total, moment) = weighted_sums(body, &sample.arms, &body.lambda);
    let excess = body.density_ratio - 1.0;
    let dt = parameters.dt;
    let inertia = body.inertia_lab();
    let acceleration = sub(scale(sub(rigid.0, sample.velocity_before), 1.0 / dt), parameters.gravity);
    let omega = sample.angular_velocity_before;
    let angular = add(scale(multiply(inertia, sub(rigid.1, omega)), 1.0 / dt), cross(omega, multiply(inertia, omega)));
    (add(total, scale(acceleration, excess * body.points.volume)), add(moment, scale(angular, excess)))
}

/// Eqs. (25)-(26): new U and omega of every body from the predicted velocity in `velocity`,
/// written into the bodies; on a split grid every rank computes every body from the same
/// gathered point velocities. Every rank calls it.
pub fn update_velocities(
    grid: &Grid,
    velocity: &VectorField,
    bodies: &mut [Body],
    samples: &[PointSamples],
    parameters: &ForcingParameters,
) {
    let fixed: Vec<bool> = bodies.iter().map(|body| body.mobility == Mobility::Fixed).collect();
    let sampled = forcing::velocities_at_points(grid, parameters.kernel, velocity, samples, |b| fixed[b]);
    bodies.par_iter_mut().zip(samples).zip(&sampled).for_each(|((body, sample), sampled)| {
        (body.rigid.velocity, body.rigid.angular_velocity) = rigid_velocities(body, sample, sampled, parameters);
    });
}

/// The collision sub-steps of one fluid step of length `dt`: impulses from Eq. (4), then the
/// move of Eq. (29), S times. F_C and T_C of each body are the sub-step averages. Returns the
/// contacts of the last sub-step.
pub fn collision_substeps(model: &CollisionModel, bodies: &mut [Body], dt: f64) -> u64 {
    let substeps = model.substeps.max(1);
    let h = dt / f64::from(substeps);
    for body in bodies.iter_mut() {
        body.loads.force_collision = [0.0; 3];
        body.loads.torque_collision = [0.0; 3];
    }
    let mut contacts = 0;
    for _ in 0..substeps {
        let (loads, count) = collisions::collision_loads(model, bodies);
        contacts = count;
        for (body, (force, torque)) in bodies.iter_mut().zip(loads) {
            let weight = 1.0 / f64::from(substeps);
            body.loads.force_collision = add(body.loads.force_collision, scale(force, weight));
            body.loads.torque_collision = add(body.loads.torque_collision, scale(torque, weight));
            if body.mobility == Mobility::Fixed {
                body.rigid.quaternion = integrate_rotation(body.rigid.quaternion, body.spin, h);
                continue;
            }
            let mass = body.mass();
            let mut velocity = add(body.rigid.velocity, scale(force, h / mass));
            let mut angular = body.rigid.angular_velocity;
            if torque != [0.0; 3] {
                angular = add(angular, body.angular_response(scale(torque, h)));
            }
            if body.mobility == Mobility::InPlane {
                velocity[2] = 0.0;
            }
            body.rigid.velocity = velocity;
            body.rigid.angular_velocity = angular;
            body.rigid.position = model.periodic_box.wrap(add(body.rigid.position, scale(velocity, h)));
            body.rigid.quaternion = integrate_rotation(body.rigid.quaternion, angular, h);
        }
    }
    contacts
}
