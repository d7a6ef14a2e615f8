//! What the run loop reads off the simulation for the logs: the channel records of
//! [`super::records`], filled from the state through public accessors only.

use crate::geometry::{norm, rotate_inverse};
use crate::grid::{Field, Grid, Location};
use crate::particles::{Body, BodyKind};

use super::Simulation;
use super::records::{
    DiagnosticsRecord, FieldPlaneRecord, ObstacleRecord, ObstaclesRecord, ParticleRecord, ParticlesRecord,
};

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
        coupling_iterations: simulation.coupling.iterations,
        coupling_residual: simulation.coupling.residual,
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

/// Whether `point` lies inside `body` (its squirmer sphere or obstacle shape), minimum image.
fn body_contains(simulation: &Simulation, body: &Body, point: [f64; 3]) -> bool {
    let model = &simulation.collision_model;
    let arm = model.periodic_box.separation(body.rigid.position, point);
    match body.kind {
        BodyKind::Squirmer => norm(arm) < simulation.squirmer.radius,
        BodyKind::Obstacle { index } => {
            model.obstacle_shapes[index].signed_distance(rotate_inverse(body.rigid.quaternion, arm)) < 0.0
        }
    }
}

/// Whether `point` lies inside any body.
fn is_solid(simulation: &Simulation, point: [f64; 3]) -> bool {
    simulation.state.bodies.iter().any(|body| body_contains(simulation, body, point))
}

/// Velocity component `component` at the centre of cell `index`: the mean of the two faces of
/// the cell it lives on (the upper face wraps along periodic axes; a bounded z axis stores both
/// boundary faces).
fn centred_velocity(simulation: &Simulation, component: usize, index: [usize; 3]) -> f64 {
    let grid = &simulation.grid;
    let field: &Field = &simulation.state.fluid.velocity.components[component];
    let [i, j, k] = index;
    let mut next = index;
    next[component] += 1;
    if component < 2 {
        next[component] %= grid.cells[component];
    } else if next[2] >= field.shape[2] {
        next[2] = 0;
    }
    0.5 * (field.data[field.index(i, j, k)] + field.data[field.index(next[0], next[1], next[2])])
}

/// The whole flow at the cell centres, x fastest (`i + nx * (j + ny * k)`), for export.
#[derive(Debug, Clone, PartialEq)]
pub struct CellCentredFields {
    pub cells: [usize; 3],
    pub spacing: f64,
    /// u, v, w at the cell centres, as [`field_planes`] samples them.
    pub velocity: [Vec<f64>; 3],
    pub pressure: Vec<f64>,
    /// 1 where the cell centre lies inside a squirmer or an obstacle, else 0.
    pub solid: Vec<u8>,
}

/// Velocity, pressure and solid mask at every cell centre. The mask visits only the cells in
/// each body's bounding box (a full test of every cell against every body would take minutes
/// at the paper's size).
pub fn cell_centred_fields(simulation: &Simulation) -> CellCentredFields {
    let grid = &simulation.grid;
    let [nx, ny, nz] = grid.cells;
    let count = nx * ny * nz;
    let mut velocity: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(count));
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                for (component, values) in velocity.iter_mut().enumerate() {
                    values.push(centred_velocity(simulation, component, [i, j, k]));
                }
            }
        }
    }
    let mut solid = vec![0u8; count];
    let model = &simulation.collision_model;
    let periodic = model.periodic_box.periodic;
    for body in &simulation.state.bodies {
        let reach = match body.kind {
            BodyKind::Squirmer => simulation.squirmer.radius,
            BodyKind::Obstacle { index } => {
                let shape = &model.obstacle_shapes[index];
                shape.in_plane_extent().hypot(0.5 * shape.height())
            }
        };
        // Cell index ranges covering centre +- reach, wrapped along periodic axes.
        let ranges: [Vec<usize>; 3] = std::array::from_fn(|axis| {
            let low = ((body.rigid.position[axis] - reach) / grid.spacing - 0.5).floor() as i64;
            let high = ((body.rigid.position[axis] + reach) / grid.spacing - 0.5).ceil() as i64;
            let cells = grid.cells[axis] as i64;
            let mut indices: Vec<usize> = (low..=high)
                .filter_map(|n| {
                    if periodic[axis] {
                        Some(n.rem_euclid(cells) as usize)
                    } else {
                        (0..cells).contains(&n).then_some(n as usize)
                    }
                })
                .collect();
            indices.sort_unstable();
            indices.dedup();
            indices
        });
        for &k in &ranges[2] {
            for &j in &ranges[1] {
                for &i in &ranges[0] {
                    let cell = i + nx * (j + ny * k);
                    if solid[cell] == 0
                        && body_contains(simulation, body, grid.node_position(Location::Centre, [i, j, k]))
                    {
                        solid[cell] = 1;
                    }
                }
            }
        }
    }
    let pressure = simulation.state.fluid.pressure.data.clone();
    CellCentredFields { cells: grid.cells, spacing: grid.spacing, velocity, pressure, solid }
}

/// The two cell-centre layers along `axis` that bracket `coordinate`, the weight of the upper
/// one, and the coordinate actually sampled. Centres lie at (k + 1/2) dx. Along a periodic
/// axis the layers wrap, so every coordinate is sampled where asked; along a bounded z axis a
/// coordinate within half a cell of the boundary is sampled at the outermost centre (no
/// extrapolation), and that centre's coordinate is the one reported.
fn bracketing_layers(grid: &Grid, axis: usize, coordinate: f64) -> (usize, usize, f64, f64) {
    let count = grid.cells[axis];
    let periodic = axis < 2 || grid.z_periodic();
    let mut position = coordinate / grid.spacing - 0.5;
    if !periodic {
        position = position.clamp(0.0, (count - 1) as f64);
    }
    let lower = position.floor();
    let weight = position - lower;
    let wrap = |layer: f64| (layer as i64).rem_euclid(count as i64) as usize;
    let (below, above) =
        if periodic { (wrap(lower), wrap(lower + 1.0)) } else { (lower as usize, (lower as usize + 1).min(count - 1)) };
    let used = if periodic { coordinate } else { (position + 0.5) * grid.spacing };
    (below, above, weight, used)
}

/// Samples of velocity, pressure and solid mask on every configured plane, at the plane's own
/// coordinate: velocity (interpolated to cell centres) and pressure linearly between the two
/// cell-centre layers that bracket it (one layer exactly when it is on a centre), the solid
/// mask evaluated at the sample point itself from the bodies' shapes. In plane, samples sit at
/// the cell centres.
pub fn field_planes(simulation: &Simulation) -> Vec<FieldPlaneRecord> {
    let grid = &simulation.grid;
    let fluid = &simulation.state.fluid;
    let centred = |component: usize, index: [usize; 3]| centred_velocity(simulation, component, index);
    let sample = |index: [usize; 3]| {
        let [i, j, k] = index;
        [centred(0, index), centred(1, index), centred(2, index), fluid.pressure.data[fluid.pressure.index(i, j, k)]]
    };
    simulation
        .config
        .output
        .planes
        .iter()
        .map(|plane| {
            let axis = plane.normal.index();
            let (below, above, weight, coordinate) = bracketing_layers(grid, axis, plane.coordinate);
            let [first, second] = plane.normal.in_plane();
            let size = [grid.cells[first], grid.cells[second]];
            let count = size[0] * size[1];
            let [mut u, mut v, mut w, mut p, mut solid]: [Vec<f64>; 5] =
                std::array::from_fn(|_| Vec::with_capacity(count));
            for b in 0..size[1] {
                for a in 0..size[0] {
                    let mut index = [0; 3];
                    index[first] = a;
                    index[second] = b;
                    let (mut lower, mut upper) = (index, index);
                    lower[axis] = below;
                    upper[axis] = above;
                    let low = sample(lower);
                    // On a centre, that layer's values exactly (a zero-weight blend could turn -0 into +0).
                    let blended = if weight == 0.0 {
                        low
                    } else {
                        let high = sample(upper);
                        std::array::from_fn(|q| (1.0 - weight) * low[q] + weight * high[q])
                    };
                    for (values, value) in [&mut u, &mut v, &mut w, &mut p].into_iter().zip(blended) {
                        values.push(value);
                    }
                    let mut point = grid.node_position(Location::Centre, index);
                    point[axis] = coordinate;
                    solid.push(if is_solid(simulation, point) { 1.0 } else { 0.0 });
                }
            }
            let mut origin = grid.node_position(Location::Centre, [0, 0, 0]);
            origin[axis] = coordinate;
            FieldPlaneRecord {
                step: simulation.state.step,
                time: simulation.state.time,
                name: plane.name.clone(),
                normal: plane.normal,
                coordinate,
                size: [size[0] as u32, size[1] as u32],
                origin,
                spacing: grid.spacing,
                u,
                v,
                w,
                p,
                solid,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Boundary;

    #[test]
    fn planes_are_bracketed_by_the_two_nearest_centre_layers() {
        // Centres at 0.25, 0.75, ..., 3.75 (dx = 0.5, 8 cells).
        let bounded = Grid::new([8, 8, 8], [4.0, 4.0, 4.0], Boundary::Wall);
        assert_eq!(bracketing_layers(&bounded, 2, 2.0), (3, 4, 0.5, 2.0));
        assert_eq!(bracketing_layers(&bounded, 2, 2.25), (4, 5, 0.0, 2.25));
        assert_eq!(bracketing_layers(&bounded, 2, 2.375), (4, 5, 0.25, 2.375));
        // Within half a cell of a wall: the outermost centre.
        assert_eq!(bracketing_layers(&bounded, 2, 0.0), (0, 1, 0.0, 0.25));
        assert_eq!(bracketing_layers(&bounded, 2, 4.0), (7, 7, 0.0, 3.75));
        // Periodic axes wrap instead.
        assert_eq!(bracketing_layers(&bounded, 0, 0.0), (7, 0, 0.5, 0.0));
        assert_eq!(bracketing_layers(&bounded, 1, 3.875), (7, 0, 0.25, 3.875));
    }
}
