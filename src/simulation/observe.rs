//! What the run loop reads off the simulation for the logs: the channel records of
//! `log::records`, filled from the state through public accessors only.

use crate::grid::{Field, Location};
use crate::log::records::{
    DiagnosticsRecord, FieldPlaneRecord, ObstacleRecord, ObstaclesRecord, ParticleRecord, ParticlesRecord, encode_f64s,
};
use crate::particles::{BodyKind, norm, rotate_inverse};

use super::Simulation;

pub fn diagnostics(simulation: &Simulation) -> DiagnosticsRecord {
    let flow = simulation.flow_diagnostics();
    DiagnosticsRecord {
        step: simulation.state.step,
        time: simulation.state.time,
        kinetic_energy: flow.kinetic_energy,
        max_divergence: flow.max_divergence,
        cfl: flow.cfl,
        contacts: simulation.state.contacts,
        mean_velocity: flow.mean_velocity,
    }
}

pub fn particles(simulation: &Simulation) -> ParticlesRecord {
    let particles = simulation
        .squirmers()
        .enumerate()
        .map(|(id, body)| ParticleRecord {
            id: id as u32,
            position: body.rigid.position,
            orientation: body.orientation(),
            velocity: body.rigid.velocity,
            angular_velocity: body.rigid.angular_velocity,
            force_hydro: body.loads.force_hydro,
            torque_hydro: body.loads.torque_hydro,
            force_collision: body.loads.force_collision,
            torque_collision: body.loads.torque_collision,
        })
        .collect();
    ParticlesRecord { step: simulation.state.step, time: simulation.state.time, particles }
}

pub fn obstacles(simulation: &Simulation) -> ObstaclesRecord {
    let obstacles = simulation
        .state
        .bodies
        .iter()
        .filter_map(|body| match body.kind {
            BodyKind::Obstacle { index } => Some(ObstacleRecord {
                id: index as u32,
                shape: simulation.config.obstacles[index].shape.name().to_string(),
                position: body.rigid.position,
                quaternion: body.rigid.quaternion,
                velocity: body.rigid.velocity,
                angular_velocity: body.rigid.angular_velocity,
                force_hydro: body.loads.force_hydro,
                torque_hydro: body.loads.torque_hydro,
                force_collision: body.loads.force_collision,
                torque_collision: body.loads.torque_collision,
            }),
            BodyKind::Squirmer => None,
        })
        .collect();
    ObstaclesRecord { step: simulation.state.step, time: simulation.state.time, obstacles }
}

/// Whether `point` lies inside any body (squirmer sphere or obstacle shape).
fn is_solid(simulation: &Simulation, point: [f64; 3]) -> bool {
    let model = &simulation.collision_model;
    simulation.state.bodies.iter().any(|body| {
        let arm = model.periodic_box.separation(body.rigid.position, point);
        match body.kind {
            BodyKind::Squirmer => norm(arm) < simulation.squirmer.radius,
            BodyKind::Obstacle { index } => {
                model.obstacle_shapes[index].signed_distance(rotate_inverse(body.rigid.quaternion, arm)) < 0.0
            }
        }
    })
}

/// Cell-centred samples of velocity, pressure and solid fraction on every configured plane.
pub fn field_planes(simulation: &Simulation) -> Vec<FieldPlaneRecord> {
    let grid = &simulation.grid;
    let fluid = &simulation.state.fluid;
    let components = &fluid.velocity.components;
    let centred = |component: usize, i: usize, j: usize, k: usize| {
        let field: &Field = &components[component];
        let mut next = [i, j, k];
        next[component] += 1;
        if component < 2 {
            next[component] %= grid.cells[component];
        } else if next[2] >= field.shape[2] {
            next[2] = 0;
        }
        0.5 * (field.data[field.index(i, j, k)] + field.data[field.index(next[0], next[1], next[2])])
    };
    simulation
        .config
        .output
        .planes
        .iter()
        .map(|plane| {
            let axis = match plane.normal.as_str() {
                "x" => 0,
                "y" => 1,
                _ => 2,
            };
            let layer = ((plane.coordinate / grid.spacing).floor() as usize).min(grid.cells[axis] - 1);
            let (first, second) = match axis {
                0 => (1, 2),
                1 => (0, 2),
                _ => (0, 1),
            };
            let size = [grid.cells[first], grid.cells[second]];
            let count = size[0] * size[1];
            let mut values: [Vec<f64>; 5] = std::array::from_fn(|_| Vec::with_capacity(count));
            for b in 0..size[1] {
                for a in 0..size[0] {
                    let mut index = [0; 3];
                    index[axis] = layer;
                    index[first] = a;
                    index[second] = b;
                    let [i, j, k] = index;
                    for component in 0..3 {
                        values[component].push(centred(component, i, j, k));
                    }
                    values[3].push(fluid.pressure.data[fluid.pressure.index(i, j, k)]);
                    let centre = grid.node_position(Location::Centre, index);
                    values[4].push(if is_solid(simulation, centre) { 1.0 } else { 0.0 });
                }
            }
            let mut origin = grid.node_position(Location::Centre, [0, 0, 0]);
            origin[axis] = (layer as f64 + 0.5) * grid.spacing;
            FieldPlaneRecord {
                step: simulation.state.step,
                time: simulation.state.time,
                name: plane.name.clone(),
                normal: plane.normal.clone(),
                coordinate: origin[axis],
                size: [size[0] as u32, size[1] as u32],
                origin,
                spacing: grid.spacing,
                u: encode_f64s(&values[0]),
                v: encode_f64s(&values[1]),
                w: encode_f64s(&values[2]),
                p: encode_f64s(&values[3]),
                solid: encode_f64s(&values[4]),
            }
        })
        .collect()
}
