//! The trilinear discrete delta function that maps between the Lagrangian collocation points
//! and the Eulerian staggered grid (paper Sec. II C, after Eq. 28). Each velocity component is
//! interpolated from, and spread onto, its own staggered nodes. x and y wrap periodically; along
//! a periodic z too, while along a bounded z the weights of nodes outside the stored planes are
//! dropped (those nodes do not exist).

use crate::grid::{Field, Grid, VELOCITY_LOCATIONS, VectorField, location_offset};

use crate::geometry::Vector;

/// The eight (node index, weight) pairs of a point for one component.
#[derive(Debug, Clone, Copy)]
pub struct Stencil {
    pub nodes: [usize; 8],
    pub weights: [f64; 8],
}

/// Trilinear stencil of `point` on the nodes of component `component`.
pub fn stencil(grid: &Grid, field: &Field, component: usize, point: Vector) -> Stencil {
    let offset = location_offset(VELOCITY_LOCATIONS[component]);
    let mut base = [0i64; 3];
    let mut fraction = [0.0; 3];
    for axis in 0..3 {
        let s = point[axis] / grid.spacing - offset[axis];
        let floor = s.floor();
        base[axis] = floor as i64;
        fraction[axis] = s - floor;
    }
    let [nx, ny, planes] = field.shape.map(|n| n as i64);
    let periodic_z = grid.z_periodic();
    let mut nodes = [0usize; 8];
    let mut weights = [0.0; 8];
    for corner in 0..8 {
        let step = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
        let mut weight = 1.0;
        for axis in 0..3 {
            weight *= if step[axis] == 1 { fraction[axis] } else { 1.0 - fraction[axis] };
        }
        let i = (base[0] + step[0] as i64).rem_euclid(nx);
        let j = (base[1] + step[1] as i64).rem_euclid(ny);
        let mut k = base[2] + step[2] as i64;
        if periodic_z {
            k = k.rem_euclid(planes);
        } else if !(0..planes).contains(&k) {
            weight = 0.0;
            k = 0;
        }
        nodes[corner] = (i + nx * (j + ny * k)) as usize;
        weights[corner] = weight;
    }
    Stencil { nodes, weights }
}

/// Interpolate the three staggered components at `point`.
pub fn interpolate(grid: &Grid, field: &VectorField, point: Vector) -> Vector {
    std::array::from_fn(|component| {
        let data = &field.components[component];
        let s = stencil(grid, data, component, point);
        let mut value = 0.0;
        for corner in 0..8 {
            value += s.weights[corner] * data.data[s.nodes[corner]];
        }
        value
    })
}

/// Add `amount` (a vector) times the delta kernel at `point` to `field`: the node values grow by
/// amount * weight / dx^3, so the grid integral of what is spread equals `amount`.
pub fn spread(grid: &Grid, field: &mut VectorField, point: Vector, amount: Vector) {
    let inverse_volume = 1.0 / grid.cell_volume();
    for component in 0..3 {
        let data = &mut field.components[component];
        let s = stencil(grid, data, component, point);
        for corner in 0..8 {
            data.data[s.nodes[corner]] += amount[component] * s.weights[corner] * inverse_volume;
        }
    }
}
