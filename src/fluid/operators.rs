//! Second-order MAC difference operators: convection in divergence form, the viscous
//! Laplacian, the divergence of a face field and the gradient of a centre field. Stencils read
//! ghost-padded copies (`grid::fill_padded`), so boundary kinds enter only through the ghosts.

use rayon::prelude::*;

use crate::config::Boundary;
use crate::grid::{Field, Grid, Padded};

/// Offset, in a padded array, of the neighbour at integer displacement `d` (entries -1..=1).
fn offset(padded: &Padded, d: [isize; 3]) -> isize {
    let [sx, sy, sz] = padded.strides();
    d[0] * sx as isize + d[1] * sy as isize + d[2] * sz as isize
}

fn unit(axis: usize) -> [isize; 3] {
    let mut e = [0; 3];
    e[axis] = 1;
    e
}

/// (u . grad u)_c in divergence form, d(u_c u_d)/dx_d, at the nodes of component `c`. The flux
/// of c through the face between node n and n + e_d is (mean of u_c along d) times (mean of u_d
/// along c), the energy-conserving MAC form:
/// H_c = sum_d [(u_c(n) + u_c(n+e_d)) (u_d(n+e_d-e_c) + u_d(n+e_d))
///            - (u_c(n-e_d) + u_c(n)) (u_d(n-e_c) + u_d(n))] / (4 dx).
/// All three components share node indices (i, j, k), so u_d(n) is the node of the same index.
pub fn convection(grid: &Grid, velocity: &[Padded; 3], c: usize, out: &mut Field) {
    let inverse_dx = 1.0 / grid.spacing;
    let [nx, ny, _] = out.shape;
    let own = &velocity[c];
    let ec = unit(c);
    // Per direction d: offsets into u_c (+e_d, -e_d) and into u_d (+e_d-e_c, +e_d, -e_c).
    let stencils: [(isize, isize, isize, isize, isize); 3] = std::array::from_fn(|d| {
        let ed = unit(d);
        let other = &velocity[d];
        (
            offset(own, ed),
            offset(own, [-ed[0], -ed[1], -ed[2]]),
            offset(other, [ed[0] - ec[0], ed[1] - ec[1], ed[2] - ec[2]]),
            offset(other, ed),
            offset(other, [-ec[0], -ec[1], -ec[2]]),
        )
    });
    out.data.par_chunks_mut(nx * ny).enumerate().for_each(|(k, plane)| {
        for j in 0..ny {
            let own_row = own.at(0, j, k) as isize;
            let other_rows: [isize; 3] = std::array::from_fn(|d| velocity[d].at(0, j, k) as isize);
            for i in 0..nx {
                let n = own_row + i as isize;
                let uc = |o: isize| own.data[(n + o) as usize];
                let centre = uc(0);
                let mut sum = 0.0;
                for (d, &(plus_c, minus_c, plus_d_back, plus_d, minus_d)) in stencils.iter().enumerate() {
                    let m = other_rows[d] + i as isize;
                    let ud = |o: isize| velocity[d].data[(m + o) as usize];
                    let plus = (centre + uc(plus_c)) * (ud(plus_d_back) + ud(plus_d));
                    let minus = (uc(minus_c) + centre) * (ud(minus_d) + ud(0));
                    sum += plus - minus;
                }
                plane[i + nx * j] = 0.25 * inverse_dx * sum;
            }
        }
    });
}

/// The explicit terms of Eq. (18) for one component, added to its velocity in one pass:
/// u += dt [lap(u)/(2 Re) - (3 H^n - H^{n-1})/2 + f + lambda^n], with lap the 7-point Laplacian of
/// the padded copy of u.
pub struct ExplicitTerms<'a> {
    pub padded: &'a Padded,
    pub convection_now: &'a [f64],
    pub convection_before: &'a [f64],
    pub forcing: &'a [f64],
    pub uniform_force: f64,
    pub half_viscosity: f64,
    pub dt: f64,
}

pub fn add_explicit_terms(grid: &Grid, terms: &ExplicitTerms, velocity: &mut Field) {
    let scale = 1.0 / (grid.spacing * grid.spacing);
    let [nx, ny, _] = velocity.shape;
    let padded = terms.padded;
    let [sx, sy, sz] = padded.strides();
    let plane_len = nx * ny;
    velocity.data.par_chunks_mut(plane_len).enumerate().for_each(|(k, plane)| {
        for j in 0..ny {
            let row = padded.at(0, j, k);
            let first = k * plane_len + j * nx;
            for i in 0..nx {
                let p = row + i;
                let d = &padded.data;
                let laplacian =
                    scale * (d[p - sx] + d[p + sx] + d[p - sy] + d[p + sy] + d[p - sz] + d[p + sz] - 6.0 * d[p]);
                let n = first + i;
                plane[i + nx * j] += terms.dt
                    * (terms.half_viscosity * laplacian
                        - (1.5 * terms.convection_now[n] - 0.5 * terms.convection_before[n])
                        + terms.uniform_force
                        + terms.forcing[n]);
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
