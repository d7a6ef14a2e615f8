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
pub fn convection<'a>(grid: &Grid, velocity: &'a [Padded; 3], c: usize, out: &mut Field) {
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
    let factor = 0.25 * inverse_dx;
    out.data.par_chunks_mut(nx * ny).enumerate().for_each(|(k, plane)| {
        for (j, out_row) in plane.chunks_exact_mut(nx).enumerate() {
            // Every stencil point of a row is a contiguous row of a padded array: work on
            // slices, so the inner loops run without index arithmetic or bounds checks.
            let own_start = own.at(0, j, k) as isize;
            let row = |data: &'a [f64], start: isize| &data[start as usize..][..nx];
            let uc0 = row(&own.data, own_start);
            out_row.fill(0.0);
            for (d, &(plus_c, minus_c, plus_d_back, plus_d, minus_d)) in stencils.iter().enumerate() {
                let other = &velocity[d];
                let other_start = other.at(0, j, k) as isize;
                let (ucp, ucm) = (row(&own.data, own_start + plus_c), row(&own.data, own_start + minus_c));
                let udpb = row(&other.data, other_start + plus_d_back);
                let udp = row(&other.data, other_start + plus_d);
                let udm = row(&other.data, other_start + minus_d);
                let ud0 = row(&other.data, other_start);
                for i in 0..nx {
                    let plus = (uc0[i] + ucp[i]) * (udpb[i] + udp[i]);
                    let minus = (ucm[i] + uc0[i]) * (udm[i] + ud0[i]);
                    out_row[i] += plus - minus;
                }
            }
            out_row.iter_mut().for_each(|value| *value *= factor);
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
        for (j, out_row) in plane.chunks_exact_mut(nx).enumerate() {
            let centre = padded.at(0, j, k);
            let row = |start: usize| &padded.data[start..][..nx];
            let (west, east) = (row(centre - sx), row(centre + sx));
            let (south, north) = (row(centre - sy), row(centre + sy));
            let (below, above) = (row(centre - sz), row(centre + sz));
            let middle = row(centre);
            let first = k * plane_len + j * nx;
            let now = &terms.convection_now[first..][..nx];
            let before = &terms.convection_before[first..][..nx];
            let forcing = &terms.forcing[first..][..nx];
            for i in 0..nx {
                let laplacian =
                    scale * (west[i] + east[i] + south[i] + north[i] + below[i] + above[i] - 6.0 * middle[i]);
                out_row[i] += terms.dt
                    * (terms.half_viscosity * laplacian - (1.5 * now[i] - 0.5 * before[i])
                        + terms.uniform_force
                        + forcing[i]);
            }
        }
    });
}

/// Row (0..nx, j, k) of a field.
fn field_row(field: &Field, j: usize, k: usize) -> &[f64] {
    &field.data[field.index(0, j, k)..][..field.shape[0]]
}

/// Discrete divergence of the face velocity at cell centres.
pub fn divergence(grid: &Grid, velocity: &[Field; 3], out: &mut Field) {
    let [nx, ny, _] = grid.cells;
    let inverse_dx = 1.0 / grid.spacing;
    let [u, v, w] = velocity;
    out.data.par_chunks_mut(nx * ny).enumerate().for_each(|(k, plane)| {
        // Periodic z stores nz faces and wraps; otherwise face nz is stored.
        let k_up = if k + 1 < w.shape[2] { k + 1 } else { 0 };
        for (j, out_row) in plane.chunks_exact_mut(nx).enumerate() {
            let j_up = if j + 1 < ny { j + 1 } else { 0 };
            let (u_row, v_row, v_next) = (field_row(u, j, k), field_row(v, j, k), field_row(v, j_up, k));
            let (w_row, w_next) = (field_row(w, j, k), field_row(w, j, k_up));
            for i in 0..nx {
                let i_up = if i + 1 < nx { i + 1 } else { 0 };
                out_row[i] = inverse_dx * ((u_row[i_up] - u_row[i]) + (v_next[i] - v_row[i]) + (w_next[i] - w_row[i]));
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
    let row = |j: usize, k: usize| field_row(scalar, j, k);
    let [u, v, w] = velocity;
    u.data.par_chunks_mut(nx * ny).zip(v.data.par_chunks_mut(nx * ny)).enumerate().for_each(
        |(k, (u_plane, v_plane))| {
            for (j, (u_row, v_row)) in u_plane.chunks_exact_mut(nx).zip(v_plane.chunks_exact_mut(nx)).enumerate() {
                let j_down = if j == 0 { ny - 1 } else { j - 1 };
                let (centre, south) = (row(j, k), row(j_down, k));
                for i in 0..nx {
                    let i_down = if i == 0 { nx - 1 } else { i - 1 };
                    u_row[i] -= scale * (centre[i] - centre[i_down]);
                    v_row[i] -= scale * (centre[i] - south[i]);
                }
            }
        },
    );
    let planes = w.shape[2];
    let boundary = grid.boundary_z;
    w.data.par_chunks_mut(nx * ny).enumerate().for_each(|(k, w_plane)| {
        // Which cells the gradient at face k joins: (upper, lower, how), how = 0 a difference,
        // 1 twice the upper (zero on the bottom face), 2 minus twice the lower, 3 prescribed.
        let (upper, lower, how) = match boundary {
            Boundary::Periodic => (k, if k == 0 { nz - 1 } else { k - 1 }, 0),
            _ if k > 0 && k < planes - 1 => (k, k - 1, 0),
            Boundary::Wall => return,
            _ if k == 0 => (0, 0, 1),
            _ => (nz - 1, nz - 1, 2),
        };
        for (j, w_row) in w_plane.chunks_exact_mut(nx).enumerate() {
            let (above, below) = (row(j, upper), row(j, lower));
            for i in 0..nx {
                let difference = match how {
                    0 => above[i] - below[i],
                    1 => 2.0 * above[i],
                    _ => -2.0 * below[i],
                };
                w_row[i] -= scale * difference;
            }
        }
    });
}
