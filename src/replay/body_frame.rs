//! Changes between the lab frame and an obstacle's body frame. The logged quaternion (w, x, y, z)
//! turns body vectors into lab vectors; its conjugate turns lab vectors into body vectors, as the
//! direction statistics of Fig. 12 and the density maps of Fig. 13 need.

use crate::geometry::PeriodicBox;
use crate::geometry::rotate_inverse;
use crate::simulation::records::{ObstacleRecord, ObstaclesRecord, ParticlesRecord};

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
        .map(|particle| rotate_inverse(obstacle.quaternion, periodic.separation(obstacle.position, particle.position)))
        .collect()
}
