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
    pub nodes: [usize; 64],
    pub weights: [f64; 64],
    pub count: usize,
}

fn support() -> usize {
    static W: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *W.get_or_init(|| std::env::var("SQUIRM_KERNEL").ok().and_then(|v| v.parse().ok()).unwrap_or(2))
}

/// 1-D weights of the kernel of support `w` at `s` (node units): first node index and weights.
fn weights_1d(w: usize, s: f64) -> (i64, [f64; 4]) {
    let mut out = [0.0; 4];
    match w {
        2 => {
            let f = s.floor();
            let t = s - f;
            out[0] = 1.0 - t;
            out[1] = t;
            (f as i64, out)
        }
        3 => {
            let c = (s + 0.5).floor();
            for (n, o) in out.iter_mut().enumerate().take(3) {
                let r = (s - (c - 1.0 + n as f64)).abs();
                *o = if r <= 0.5 {
                    (1.0 + (1.0 - 3.0 * r * r).sqrt()) / 3.0
                } else if r <= 1.5 {
                    (5.0 - 3.0 * r - (1.0 - 3.0 * (1.0 - r) * (1.0 - r)).max(0.0).sqrt()) / 6.0
                } else {
                    0.0
                };
            }
            (c as i64 - 1, out)
        }
        _ => {
            let f = s.floor();
            for (n, o) in out.iter_mut().enumerate() {
                let r = (s - (f - 1.0 + n as f64)).abs();
                *o = if r <= 1.0 {
                    (3.0 - 2.0 * r + (1.0 + 4.0 * r - 4.0 * r * r).sqrt()) / 8.0
                } else if r <= 2.0 {
                    (5.0 - 2.0 * r - (-7.0 + 12.0 * r - 4.0 * r * r).max(0.0).sqrt()) / 8.0
                } else {
                    0.0
                };
            }
            (f as i64 - 1, out)
        }
    }
}

/// Trilinear stencil of `point` on the nodes of component `component`.
pub fn stencil(grid: &Grid, field: &Field, component: usize, point: Vector) -> Stencil {
    let offset = location_offset(VELOCITY_LOCATIONS[component]);
    let w = support();
    let mut base = [0i64; 3];
    let mut one_d = [[0.0; 4]; 3];
    for axis in 0..3 {
        let s = point[axis] / grid.spacing - offset[axis];
        (base[axis], one_d[axis]) = weights_1d(w, s);
    }
    let [nx, ny, planes] = field.shape.map(|n| n as i64);
    let periodic_z = grid.z_periodic();
    let mut nodes = [0usize; 64];
    let mut weights = [0.0; 64];
    let count = w * w * w;
    for corner in 0..count {
        let step = [corner % w, (corner / w) % w, corner / (w * w)];
        let mut weight = 1.0;
        for axis in 0..3 {
            weight *= one_d[axis][step[axis]];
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
    Stencil { nodes, weights, count }
}

/// Interpolate the three staggered components at `point`.
pub fn interpolate(grid: &Grid, field: &VectorField, point: Vector) -> Vector {
    std::array::from_fn(|component| {
        let data = &field.components[component];
        let s = stencil(grid, data, component, point);
        let mut value = 0.0;
        for corner in 0..s.count {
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
        for corner in 0..s.count {
            data.data[s.nodes[corner]] += amount[component] * s.weights[corner] * inverse_volume;
        }
    }
}
