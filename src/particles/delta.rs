//! The discrete delta functions that map between the Lagrangian collocation points and the
//! Eulerian staggered grid (paper Sec. II C, after Eq. 28). Each velocity component is
//! interpolated from, and spread onto, its own staggered nodes. x and y wrap periodically; along
//! a periodic z too, while along a bounded z the weights of nodes outside the stored planes are
//! dropped (those nodes do not exist).
//!
//! Two kernels, each a product of one-dimensional weights phi(r), r the distance to a node in
//! cells:
//! - [`Kernel::Trilinear`], the paper's: phi = 1 - |r| on two nodes per axis;
//! - [`Kernel::Roma`], the three-point function of Roma, Peskin & Berger (J. Comput. Phys. 153,
//!   509, 1999): phi = (1 + sqrt(1 - 3 r^2))/3 for |r| <= 1/2, (5 - 3|r| - sqrt(1 - 3 (1 -
//!   |r|)^2))/6 for 1/2 <= |r| <= 3/2. Besides sum phi = 1 and sum r phi = 0 it keeps sum phi^2 =
//!   1/2 wherever the point sits within its cell, so the response of the grid to a point force
//!   hardly depends on the point's sub-cell position; the trilinear kernel's sum phi^2 runs from 1
//!   (on a node) to 1/2 (mid-cell). The implicit coupling needs that (`crate::coupling`).

use crate::grid::{Field, Grid, VELOCITY_LOCATIONS, VectorField, location_offset};

use crate::geometry::Vector;

/// The delta kernel of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    Trilinear,
    Roma,
}

impl Kernel {
    /// Nodes per axis.
    pub fn width(self) -> usize {
        match self {
            Kernel::Trilinear => 2,
            Kernel::Roma => 3,
        }
    }

    /// The first node (index along the axis) and the weights of the `width` nodes from it, for a
    /// point at `s` in node units.
    fn weights(self, s: f64) -> (i64, [f64; 3]) {
        match self {
            Kernel::Trilinear => {
                let floor = s.floor();
                let fraction = s - floor;
                (floor as i64, [1.0 - fraction, fraction, 0.0])
            }
            Kernel::Roma => {
                let nearest = (s + 0.5).floor();
                let weights = [-1.0, 0.0, 1.0].map(|step| {
                    let r = (s - (nearest + step)).abs();
                    if r <= 0.5 {
                        (1.0 + (1.0 - 3.0 * r * r).sqrt()) / 3.0
                    } else {
                        (5.0 - 3.0 * r - (1.0 - 3.0 * (1.0 - r) * (1.0 - r)).max(0.0).sqrt()) / 6.0
                    }
                });
                (nearest as i64 - 1, weights)
            }
        }
    }
}

/// The (node index, weight) pairs of a point for one component: the first `count` entries.
#[derive(Debug, Clone, Copy)]
pub struct Stencil {
    pub nodes: [usize; 27],
    pub weights: [f64; 27],
    pub count: usize,
}

/// The stencil of `kernel` at `point` on the nodes of component `component`.
pub fn stencil(grid: &Grid, kernel: Kernel, field: &Field, component: usize, point: Vector) -> Stencil {
    let offset = location_offset(VELOCITY_LOCATIONS[component]);
    let width = kernel.width();
    let mut first = [0i64; 3];
    let mut axis_weights = [[0.0; 3]; 3];
    for axis in 0..3 {
        (first[axis], axis_weights[axis]) = kernel.weights(point[axis] / grid.spacing - offset[axis]);
    }
    let [nx, ny, planes] = field.shape.map(|n| n as i64);
    let periodic_z = grid.z_periodic();
    let mut stencil = Stencil { nodes: [0; 27], weights: [0.0; 27], count: width * width * width };
    for corner in 0..stencil.count {
        let step = [corner % width, (corner / width) % width, corner / (width * width)];
        let mut weight = 1.0;
        for axis in 0..3 {
            weight *= axis_weights[axis][step[axis]];
        }
        let i = (first[0] + step[0] as i64).rem_euclid(nx);
        let j = (first[1] + step[1] as i64).rem_euclid(ny);
        let mut k = first[2] + step[2] as i64;
        if periodic_z {
            k = k.rem_euclid(planes);
        } else if !(0..planes).contains(&k) {
            weight = 0.0;
            k = 0;
        }
        stencil.nodes[corner] = (i + nx * (j + ny * k)) as usize;
        stencil.weights[corner] = weight;
    }
    stencil
}

/// Interpolate the three staggered components at `point`.
pub fn interpolate(grid: &Grid, kernel: Kernel, field: &VectorField, point: Vector) -> Vector {
    std::array::from_fn(|component| {
        let data = &field.components[component];
        let s = stencil(grid, kernel, data, component, point);
        let mut value = 0.0;
        for corner in 0..s.count {
            value += s.weights[corner] * data.data[s.nodes[corner]];
        }
        value
    })
}

/// Add `amount` (a vector) times the delta kernel at `point` to `field`: the node values grow by
/// amount * weight / dx^3, so the grid integral of what is spread equals `amount`.
pub fn spread(grid: &Grid, kernel: Kernel, field: &mut VectorField, point: Vector, amount: Vector) {
    let inverse_volume = 1.0 / grid.cell_volume();
    for component in 0..3 {
        let data = &mut field.components[component];
        let s = stencil(grid, kernel, data, component, point);
        for corner in 0..s.count {
            data.data[s.nodes[corner]] += amount[component] * s.weights[corner] * inverse_volume;
        }
    }
}
