//! Soft-sphere collision forces (paper Eq. 4): f = kappa_0 M (1 - d/d_c) n for every pair
//! closer than d_c, d the surface gap, between squirmers (nearest periodic image), a squirmer
//! and a wall, and a squirmer and an obstacle (gap from the obstacle's signed distance).
//! kappa_0 is `collision.stiffness` per unit squirmer mass M; d_c is `collision.range` cells.
//! This module computes the forces only; `crate::rigid_motion` applies them over the collision
//! sub-steps of a fluid step (Sec. II C), with the move of Eq. (29).
//!
//! Neighbours come from a cell list (cost O(N)). The force on each squirmer is summed over its
//! neighbours in a fixed order (cells in a fixed order, squirmers by index inside a cell), each
//! body by one thread, so the result is independent of the thread count. Obstacle-obstacle and
//! obstacle-wall contacts are not modelled (the configuration keeps obstacles apart).

use rayon::prelude::*;

use crate::geometry::BodyShape;
use crate::geometry::PeriodicBox;
use crate::geometry::{Vector, add, cross, norm, rotate, rotate_inverse, scale, sub};
use crate::particles::{Body, BodyKind};

/// Fixed parameters of the collision model.
#[derive(Debug, Clone)]
pub struct CollisionModel {
    pub squirmer_radius: f64,
    /// kappa_0 M: force at zero gap.
    pub force_at_contact: f64,
    /// d_c.
    pub range: f64,
    pub substeps: u32,
    pub periodic_box: PeriodicBox,
    /// z of the bottom and top walls, when z is bounded by walls.
    pub walls_z: Option<(f64, f64)>,
    /// Body-frame shape of each obstacle, by obstacle index.
    pub obstacle_shapes: Vec<BodyShape>,
}

impl CollisionModel {
    fn repulsion(&self, gap: f64) -> f64 {
        if gap < self.range { self.force_at_contact * (1.0 - gap / self.range) } else { 0.0 }
    }
}

/// A cell list of squirmer centres.
struct CellList {
    counts: [usize; 3],
    size: [f64; 3],
    /// Squirmer indices by cell, ascending inside a cell.
    members: Vec<Vec<usize>>,
}

impl CellList {
    fn build(model: &CollisionModel, positions: &[Vector], reach: f64) -> Self {
        let length = model.periodic_box.length;
        let counts: [usize; 3] = std::array::from_fn(|axis| ((length[axis] / reach).floor() as usize).max(1));
        let size: [f64; 3] = std::array::from_fn(|axis| length[axis] / counts[axis] as f64);
        let mut members = vec![Vec::new(); counts.iter().product()];
        for (index, position) in positions.iter().enumerate() {
            members[Self::cell_of(counts, size, *position)].push(index);
        }
        Self { counts, size, members }
    }

    fn cell_of(counts: [usize; 3], size: [f64; 3], position: Vector) -> usize {
        let c: [usize; 3] =
            std::array::from_fn(|axis| ((position[axis] / size[axis]).floor().max(0.0) as usize).min(counts[axis] - 1));
        c[0] + counts[0] * (c[1] + counts[1] * c[2])
    }

    /// Neighbouring cells of a position's cell, each once, in ascending order.
    fn neighbours(&self, position: Vector) -> Vec<usize> {
        let centre: [i64; 3] = std::array::from_fn(|axis| {
            ((position[axis] / self.size[axis]).floor().max(0.0) as i64).min(self.counts[axis] as i64 - 1)
        });
        let mut cells = Vec::with_capacity(27);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let c: [i64; 3] = [centre[0] + dx, centre[1] + dy, centre[2] + dz];
                    let wrapped: [usize; 3] =
                        std::array::from_fn(|axis| c[axis].rem_euclid(self.counts[axis] as i64) as usize);
                    cells.push(wrapped[0] + self.counts[0] * (wrapped[1] + self.counts[1] * wrapped[2]));
                }
            }
        }
        cells.sort_unstable();
        cells.dedup();
        cells
    }
}

/// Collision force and torque on every body at the current positions, and the number of
/// squirmer-squirmer, squirmer-wall and squirmer-obstacle contacts.
pub fn collision_loads(model: &CollisionModel, bodies: &[Body]) -> (Vec<(Vector, Vector)>, u64) {
    let squirmers: Vec<usize> = (0..bodies.len()).filter(|&b| bodies[b].kind == BodyKind::Squirmer).collect();
    let positions: Vec<Vector> = squirmers.iter().map(|&b| bodies[b].rigid.position).collect();
    let diameter = 2.0 * model.squirmer_radius;
    let cells = CellList::build(model, &positions, diameter + model.range);
    let obstacles: Vec<(usize, usize)> = bodies
        .iter()
        .enumerate()
        .filter_map(|(b, body)| match body.kind {
            BodyKind::Obstacle { index } => Some((b, index)),
            BodyKind::Squirmer => None,
        })
        .collect();
    // Per squirmer: force from other squirmers, walls and obstacles; and its reaction on each
    // obstacle (force, torque about the obstacle's centre).
    struct SquirmerContacts {
        force: Vector,
        reactions: Vec<(Vector, Vector)>,
        contacts: u64,
    }
    let per_squirmer: Vec<SquirmerContacts> = (0..squirmers.len())
        .into_par_iter()
        .map(|s| {
            let position = positions[s];
            let mut force = [0.0; 3];
            let mut contacts = 0;
            for cell in cells.neighbours(position) {
                for &other in &cells.members[cell] {
                    if other == s {
                        continue;
                    }
                    let separation = model.periodic_box.separation(positions[other], position);
                    let distance = norm(separation);
                    let gap = distance - diameter;
                    let magnitude = model.repulsion(gap);
                    if magnitude > 0.0 && distance > 0.0 {
                        force = add(force, scale(separation, magnitude / distance));
                        contacts += u64::from(other > s);
                    }
                }
            }
            if let Some((bottom, top)) = model.walls_z {
                for (gap, normal) in [
                    (position[2] - bottom - model.squirmer_radius, 1.0),
                    (top - position[2] - model.squirmer_radius, -1.0),
                ] {
                    let magnitude = model.repulsion(gap);
                    if magnitude > 0.0 {
                        force[2] += normal * magnitude;
                        contacts += 1;
                    }
                }
            }
            let mut reactions = Vec::with_capacity(obstacles.len());
            for &(b, index) in &obstacles {
                let obstacle = &bodies[b].rigid;
                let arm = model.periodic_box.separation(obstacle.position, position);
                let local = rotate_inverse(obstacle.quaternion, arm);
                let (distance, normal_body) = model.obstacle_shapes[index].distance_and_normal(local);
                let gap = distance - model.squirmer_radius;
                let magnitude = model.repulsion(gap);
                if magnitude > 0.0 {
                    let normal = rotate(obstacle.quaternion, normal_body);
                    let push = scale(normal, magnitude);
                    force = add(force, push);
                    let contact = sub(arm, scale(normal, model.squirmer_radius + 0.5 * gap));
                    reactions.push((scale(push, -1.0), cross(contact, scale(push, -1.0))));
                    contacts += 1;
                } else {
                    reactions.push(([0.0; 3], [0.0; 3]));
                }
            }
            SquirmerContacts { force, reactions, contacts }
        })
        .collect();
    let mut loads = vec![([0.0; 3], [0.0; 3]); bodies.len()];
    let mut contacts = 0;
    for (s, result) in per_squirmer.iter().enumerate() {
        loads[squirmers[s]].0 = result.force;
        contacts += result.contacts;
        for (o, &(b, _)) in obstacles.iter().enumerate() {
            let (force, torque) = result.reactions[o];
            loads[b].0 = add(loads[b].0, force);
            loads[b].1 = add(loads[b].1, torque);
        }
    }
    (loads, contacts)
}
