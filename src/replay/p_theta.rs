//! Direction distributions p_theta of Fig. 12: the angle, in the obstacle's body frame, of its
//! in-plane velocity U, hydrodynamic force F_H (Eq. 10), collision force F_C (the sum of the
//! Eq. 4 forces) and the density estimate of the contact force F_S (Eq. 33),
//!
//! F_S(t) = -alpha_0 * integral over the body surface of n(x, t) n dS,
//!
//! n(x, t) the squirmer number density at the surface and n the outward normal; alpha_0 is left
//! out, as in the paper, since only the direction is used. The density at the surface is
//! estimated from the squirmer centres in the body frame: every squirmer whose surface gap
//! (signed distance of its centre to the body, less its radius) is below `contact_gap` adds the
//! outward normal at its closest surface point, so F_S = -sum of those normals (up to the
//! constant shell width). A uniform density gives zero for any closed body, since the normals of
//! each level set of the distance sum to zero.
//!
//! theta = atan2(y, x) in the body frame, in [0, 2 pi), from body +x: for a wedge theta = 0
//! points into its opening and theta = pi at its apex (see `geometry::BodyShape`), so the
//! apex-first migration of Fig. 12(c) peaks between pi/2 and 3pi/2. Frames where a vector
//! vanishes (no contact, so F_C = 0) are left out of that vector's distribution.

use super::StatOutput;
use super::body_frame::{matched_frames, particles_in_body_frame};
use super::histogram::Histogram;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use crate::geometry::BodyShape;
use crate::geometry::PeriodicBox;
use crate::geometry::rotate_inverse;
use crate::simulation::records::{ObstaclesRecord, ParticlesRecord};
use std::f64::consts::PI;

/// Angle bins over [0, 2 pi): 10 degrees each.
pub const BINS: usize = 36;

/// The four distributions.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectionDistributions {
    /// Obstacle velocity U.
    pub velocity: Histogram,
    /// Hydrodynamic force F_H.
    pub force_hydro: Histogram,
    /// Collision force F_C.
    pub force_collision: Histogram,
    /// Surface-density estimate F_S of Eq. (33).
    pub force_surface: Histogram,
}

/// F_S of Eq. (33) without alpha_0, from squirmer centres in the body frame.
pub fn surface_force(shape: &BodyShape, centres_body: &[[f64; 3]], radius: f64, contact_gap: f64) -> [f64; 3] {
    let mut force = [0.0; 3];
    for centre in centres_body {
        let (distance, normal) = shape.distance_and_normal(*centre);
        if distance - radius < contact_gap {
            for axis in 0..3 {
                force[axis] -= normal[axis];
            }
        }
    }
    force
}

/// In-plane angle in [0, 2 pi) of each vector whose in-plane length is above 1e-12 of the
/// largest (an exact zero has no direction).
fn add_directions(histogram: &mut Histogram, vectors: &[[f64; 3]]) {
    let length = |v: &[f64; 3]| libm::hypot(v[0], v[1]);
    let largest = vectors.iter().map(length).fold(0.0, f64::max);
    for vector in vectors {
        if largest > 0.0 && length(vector) > 1e-12 * largest {
            let angle = libm::atan2(vector[1], vector[0]);
            histogram.add(if angle < 0.0 { angle + 2.0 * PI } else { angle });
        }
    }
}

/// The distributions of obstacle number `index` (its position in each frame) of shape `shape`.
/// F_S uses the squirmer frames logged at the same steps.
pub fn compute(
    obstacles: &[ObstaclesRecord],
    particles: &[ParticlesRecord],
    index: usize,
    shape: &BodyShape,
    periodic: &PeriodicBox,
    radius: f64,
    contact_gap: f64,
) -> DirectionDistributions {
    let empty = || Histogram::new(0.0, 2.0 * PI, BINS);
    let mut result = DirectionDistributions {
        velocity: empty(),
        force_hydro: empty(),
        force_collision: empty(),
        force_surface: empty(),
    };
    let body_vectors = |pick: fn(&crate::simulation::records::ObstacleRecord) -> [f64; 3]| -> Vec<[f64; 3]> {
        obstacles
            .iter()
            .filter_map(|frame| frame.obstacles.get(index))
            .map(|obstacle| rotate_inverse(obstacle.quaternion, pick(obstacle)))
            .collect()
    };
    add_directions(&mut result.velocity, &body_vectors(|o| o.velocity));
    add_directions(&mut result.force_hydro, &body_vectors(|o| o.force_hydro));
    add_directions(&mut result.force_collision, &body_vectors(|o| o.force_collision));
    let surface: Vec<[f64; 3]> = matched_frames(obstacles, particles)
        .into_iter()
        .filter_map(|(obstacle_frame, particle_frame)| {
            let obstacle = obstacle_frame.obstacles.get(index)?;
            let centres = particles_in_body_frame(obstacle, particle_frame, periodic);
            Some(surface_force(shape, &centres, radius, contact_gap))
        })
        .collect();
    add_directions(&mut result.force_surface, &surface);
    result
}

/// Table `theta,p_velocity,p_force_hydro,p_force_collision,p_force_surface` and the four curves.
pub fn output(distributions: &DirectionDistributions) -> StatOutput {
    let mut table = Table::new(&["theta", "p_velocity", "p_force_hydro", "p_force_collision", "p_force_surface"]);
    let theta = distributions.velocity.centres();
    let curves = [
        ("U", &distributions.velocity),
        ("F_H", &distributions.force_hydro),
        ("F_C", &distributions.force_collision),
        ("F_S (Eq. 33)", &distributions.force_surface),
    ];
    let densities: Vec<Vec<f64>> = curves.iter().map(|(_, h)| h.density()).collect();
    for (k, angle) in theta.iter().enumerate() {
        table.push_numbers(&[*angle, densities[0][k], densities[1][k], densities[2][k], densities[3][k]]);
    }
    let series = curves
        .iter()
        .zip(&densities)
        .map(|((label, _), density)| Series {
            label: label.to_string(),
            points: theta.iter().zip(density).map(|(t, p)| [*t, *p]).collect(),
            style: SeriesStyle::LineMarkers,
        })
        .collect();
    let panel = LinePanel {
        title: "Directions in the obstacle's body frame (Fig. 12)".into(),
        x_label: "theta from body +x (rad; pi = wedge apex)".into(),
        y_label: "p_theta".into(),
        x_log: false,
        y_log: false,
        series,
        join_runs: false,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
