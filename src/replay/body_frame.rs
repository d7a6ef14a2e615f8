//! Changes between the lab frame and an obstacle's body frame. The logged quaternion (w, x, y, z)
//! turns body vectors into lab vectors; its conjugate turns lab vectors into body vectors, as the
//! direction statistics of Fig. 12 and the density maps of Fig. 13 need.

use super::periodic::PeriodicBox;
use crate::log::records::{ObstacleRecord, ObstaclesRecord, ParticlesRecord};

/// Rotate `vector` by the conjugate of `quaternion`: lab to body.
pub fn lab_to_body(quaternion: [f64; 4], vector: [f64; 3]) -> [f64; 3] {
    let [w, x, y, z] = quaternion;
    rotate([w, -x, -y, -z], vector)
}

/// v' = v + 2 w (q x v) + 2 q x (q x v), for a unit quaternion (w, q).
fn rotate(quaternion: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [w, x, y, z] = quaternion;
    let q = [x, y, z];
    let first = cross(q, v);
    let second = cross(q, first);
    [
        v[0] + 2.0 * (w * first[0] + second[0]),
        v[1] + 2.0 * (w * first[1] + second[1]),
        v[2] + 2.0 * (w * first[2] + second[2]),
    ]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// The quaternion of a rotation by `angle` radians about z (for building test data and configs).
pub fn rotation_about_z(angle: f64) -> [f64; 4] {
    [libm::cos(0.5 * angle), 0.0, 0.0, libm::sin(0.5 * angle)]
}

/// Obstacle and particle frames logged at the same step, in time order (both channels share
/// the `log_every` cadence; frames of one channel missing from the other are skipped).
pub fn matched_frames<'a>(
    obstacles: &'a [ObstaclesRecord],
    particles: &'a [ParticlesRecord],
) -> Vec<(&'a ObstaclesRecord, &'a ParticlesRecord)> {
    let mut pairs = Vec::new();
    let mut cursor = 0;
    for obstacle_frame in obstacles {
        while cursor < particles.len() && particles[cursor].step < obstacle_frame.step {
            cursor += 1;
        }
        if cursor < particles.len() && particles[cursor].step == obstacle_frame.step {
            pairs.push((obstacle_frame, &particles[cursor]));
        }
    }
    pairs
}

/// Squirmer centres relative to an obstacle, minimum image, rotated into its body frame.
pub fn particles_in_body_frame(
    obstacle: &ObstacleRecord,
    particles: &ParticlesRecord,
    periodic: &PeriodicBox,
) -> Vec<[f64; 3]> {
    particles
        .particles
        .iter()
        .map(|particle| lab_to_body(obstacle.quaternion, periodic.separation(obstacle.position, particle.position)))
        .collect()
}
