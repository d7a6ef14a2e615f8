//! Second-order MAC difference operators: convection in divergence form, the viscous
//! Laplacian, the divergence of a face field and the gradient of a centre field. Stencils read
//! ghost-padded copies (`grid::fill_padded`), so boundary kinds enter only through the ghosts.

use rayon::prelude::*;

use crate::config::Boundary;
use crate::grid::{Field, Grid, Padded};

/// Index of node (i, j, k) + offset in a padded array, offsets in -1..=1.
#[inline]
fn padded_index(padded: &Padded, node: [usize; 3], offset: [isize; 3]) -> usize {
    let [sx, sy, sz] = padded.strides();
    let shifted = |axis: usize| (node[axis] as isize + 1 + offset[axis]) as usize;
    shifted(0) * sx + shifted(1) * sy + shifted(2) * sz
}

fn unit(axis: usize) -> [isize; 3] {
    let mut e = [0; 3];
    e[axis] = 1;
    e
}

fn add(a: [isize; 3], b: [isize; 3]) -> [isize; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn neg(a: [isize; 3]) -> [isize; 3] {
    [-a[0], -a[1], -a[2]]
}

/// (u . grad u)_c in divergence form, d(u_c u_d)/dx_d, at the nodes of component `c`. The flux
/// of c through the face between node n and n + e_d is (mean of u_c along d) times (mean of u_d
/// along c), the energy-conserving MAC form.
pub fn convection(grid: &Grid, velocity: &[Padded; 3], c: usize, out: &mut Field) {
    let inverse_dx = 1.0 / grid.spacing;
    let [nx, ny, _] = out.shape;
    let ec = unit(c);
    out.data.par_chunks_mut(nx * ny).enumerate().for_each(|(k, plane)| {
        for j in 0..ny {
            for i in 0..nx {
                let node = [i, j, k];
                let mut sum = 0.0;
                for d in 0..3 {
                    let ed = unit(d);
                    let uc = |o| velocity[c].data[padded_index(&velocity[c], node, o)];
                    let ud = |o| velocity[d].data[padded_index(&velocity[d], node, o)];
                    let plus = (uc([0; 3]) + uc(ed)) * (ud(add(ed, neg(ec))) + ud(ed));
                    let minus = (uc(neg(ed)) + uc([0; 3])) * (ud(neg(ec)) + ud([0; 3]));
                    sum += plus - minus;
                }
                plane[i + nx * j] = 0.25 * inverse_dx * sum;
            }
        }
    });
}

/// 7-point Laplacian of a padded component at its interior nodes, written to `out`.
pub fn laplacian(grid: &Grid, padded: &Padded, out: &mut Field) {
    let scale = 1.0 / (grid.spacing * grid.spacing);
    let [nx, ny, _] = out.shape;
    let [sx, sy, sz] = padded.strides();
    out.data.par_chunks_mut(nx * ny).enumerate().for_each(|(k, plane)| {
        for j in 0..ny {
            let row = padded.at(0, j, k);
            for i in 0..nx {
                let p = row + i;
                let d = &padded.data;
                plane[i + nx * j] =
                    scale * (d[p - sx] + d[p + sx] + d[p - sy] + d[p + sy] + d[p - sz] + d[p + sz] - 6.0 * d[p]);
            }
        }
    });
}

/// Discrete divergence of the face velocity at cell centres.
pub fn divergence(grid: &Grid, velocity: &[Field; 3], out: &mut Field) {
    let [nx, ny, _] = grid.cells;
    let inverse_dx = 1.0 / grid.spacing;
    let [u, v, w] = velocity;
    out.data.par_chunks_mut(nx * ny).enumerate().for_each(|(k, plane)| {
        // Periodic z stores nz faces and wraps; otherwise face nz is stored.
        let k_up = if k + 1 < w.shape[2] { k + 1 } else { 0 };
        for j in 0..ny {
            let j_up = if j + 1 < ny { j + 1 } else { 0 };
            for i in 0..nx {
                let i_up = if i + 1 < nx { i + 1 } else { 0 };
                plane[i + nx * j] = inverse_dx
                    * ((u.data[u.index(i_up, j, k)] - u.data[u.index(i, j, k)])
                        + (v.data[v.index(i, j_up, k)] - v.data[v.index(i, j, k)])
                        + (w.data[w.index(i, j, k_up)] - w.data[w.index(i, j, k)]));
            }
        }
    });
}

/// velocity -= factor * grad(scalar) on every face that is not prescribed. On a far-field z
/// boundary the scalar is zero on the boundary face (ghost = -value); on a wall the boundary
/// faces keep their prescribed w.
pub fn subtract_gradient(grid: &Grid, scalar: &Field, factor: f64, velocity: &mut [Field; 3]) {
    let [nx, ny, nz] = grid.cells;
    let scale = factor / grid.spacing;
    let at = |i: usize, j: usize, k: usize| scalar.data[scalar.index(i, j, k)];
    let [u, v, w] = velocity;
    u.data.par_chunks_mut(nx * ny).zip(v.data.par_chunks_mut(nx * ny)).enumerate().for_each(
        |(k, (u_plane, v_plane))| {
            for j in 0..ny {
                let j_down = if j == 0 { ny - 1 } else { j - 1 };
                for i in 0..nx {
                    let i_down = if i == 0 { nx - 1 } else { i - 1 };
                    let centre = at(i, j, k);
                    u_plane[i + nx * j] -= scale * (centre - at(i_down, j, k));
                    v_plane[i + nx * j] -= scale * (centre - at(i, j_down, k));
                }
            }
        },
    );
    let planes = w.shape[2];
    let boundary = grid.boundary_z;
    w.data.par_chunks_mut(nx * ny).enumerate().for_each(|(k, w_plane)| {
        for j in 0..ny {
            for i in 0..nx {
                let difference = match boundary {
                    Boundary::Periodic => at(i, j, k) - at(i, j, if k == 0 { nz - 1 } else { k - 1 }),
                    _ if k > 0 && k < planes - 1 => at(i, j, k) - at(i, j, k - 1),
                    Boundary::Wall => 0.0,
                    _ if k == 0 => 2.0 * at(i, j, 0),
                    _ => -2.0 * at(i, j, nz - 1),
                };
                w_plane[i + nx * j] -= scale * difference;
            }
        }
    });
}
