//! The explicit part of the momentum equation (Eq. 18's right-hand side) with second-order MAC
//! differences: convection in divergence form, the viscous Laplacian and the pressure gradient,
//! fused into one pass per velocity component (each node's stencil read once, H^n written where
//! H^{n-1} was). Stencils read ghost-padded copies (`grid::fill_padded`), so boundary kinds
//! enter only through the ghosts (and the pressure gradient's z closure). The divergence and
//! the projection's gradient are Fourier multipliers in `spectral::Projection`.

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

/// The right-hand side of Eq. (18) for component `c`, in one pass over its nodes: `velocity`
/// (u^n on entry) becomes u^n + dt [-grad p^n - (3 H^n - H^{n-1})/2 + lap(u^n)/(2 Re) + f +
/// lambda^n], and `convection` (H^{n-1} on entry, unread on the first step, where H^{-1} = H^n)
/// becomes H^n. Stencils read the padded copies of u^n, so `velocity` can be overwritten.
///
/// H_c = (u . grad u)_c in divergence form, d(u_c u_d)/dx_d, at the nodes of component c. The
/// flux of c through the face between node n and n + e_d is (mean of u_c along d) times (mean
/// of u_d along c), the energy-conserving MAC form:
/// H_c = sum_d [(u_c(n) + u_c(n+e_d)) (u_d(n+e_d-e_c) + u_d(n+e_d))
///            - (u_c(n-e_d) + u_c(n)) (u_d(n-e_c) + u_d(n))] / (4 dx).
/// All three components share node indices (i, j, k), so u_d(n) is the node of the same index.
/// lap is the 7-point Laplacian of u_c.
pub struct ExplicitTerms<'a> {
    pub padded: &'a [Padded; 3],
    pub pressure: &'a Field,
    /// The pressure plane below this rank's first (`grid::neighbour_planes`).
    pub pressure_below: &'a [f64],
    /// The pressure row south of this rank's first row, plane by plane (`grid::neighbour_rows`).
    pub pressure_south: &'a [f64],
    pub forcing: &'a Field,
    pub uniform_force: f64,
    pub half_viscosity: f64,
    pub dt: f64,
    pub first_step: bool,
}

pub fn momentum_right_hand_side<'a>(
    grid: &Grid,
    terms: &ExplicitTerms<'a>,
    c: usize,
    convection: &mut Field,
    velocity: &mut Field,
) {
    let inverse_dx = 1.0 / grid.spacing;
    let laplacian_scale = inverse_dx * inverse_dx;
    let [nx, ny, _] = velocity.shape;
    let plane_len = nx * ny;
    let own = &terms.padded[c];
    let [sx, sy, sz] = own.strides();
    let ec = unit(c);
    // Per direction d: offsets into u_c (+e_d, -e_d) and into u_d (+e_d-e_c, +e_d, -e_c).
    let stencils: [(isize, isize, isize, isize, isize); 3] = std::array::from_fn(|d| {
        let ed = unit(d);
        let other = &terms.padded[d];
        (
            offset(own, ed),
            offset(own, [-ed[0], -ed[1], -ed[2]]),
            offset(other, [ed[0] - ec[0], ed[1] - ec[1], ed[2] - ec[2]]),
            offset(other, ed),
            offset(other, [-ec[0], -ec[1], -ec[2]]),
        )
    });
    let factor = 0.25 * inverse_dx;
    let dt = terms.dt;
    velocity.data.par_chunks_mut(plane_len).zip(convection.data.par_chunks_mut(plane_len)).enumerate().for_each(
        |(k, (plane, convection_plane))| {
            let mut now = vec![0.0; nx];
            let mut gradient = vec![0.0; nx];
            for (j, (out_row, convection_row)) in
                plane.chunks_exact_mut(nx).zip(convection_plane.chunks_exact_mut(nx)).enumerate()
            {
                // Every stencil point of a row is a contiguous row of a padded array: work on
                // slices, so the inner loops run without index arithmetic or bounds checks.
                let own_start = own.at(0, j, k) as isize;
                let row = |data: &'a [f64], start: isize| &data[start as usize..][..nx];
                let uc0 = row(&own.data, own_start);
                now.fill(0.0);
                for (d, &(plus_c, minus_c, plus_d_back, plus_d, minus_d)) in stencils.iter().enumerate() {
                    let other = &terms.padded[d];
                    let other_start = other.at(0, j, k) as isize;
                    let (ucp, ucm) = (row(&own.data, own_start + plus_c), row(&own.data, own_start + minus_c));
                    let udpb = row(&other.data, other_start + plus_d_back);
                    let udp = row(&other.data, other_start + plus_d);
                    let udm = row(&other.data, other_start + minus_d);
                    let ud0 = row(&other.data, other_start);
                    for i in 0..nx {
                        let plus = (uc0[i] + ucp[i]) * (udpb[i] + udp[i]);
                        let minus = (ucm[i] + uc0[i]) * (udm[i] + ud0[i]);
                        now[i] += plus - minus;
                    }
                }
                now.iter_mut().for_each(|value| *value *= factor);
                if terms.first_step {
                    convection_row.copy_from_slice(&now);
                }
                pressure_gradient_row(grid, terms, c, j, k, &mut gradient);
                let (west, east) = (row(&own.data, own_start - sx as isize), row(&own.data, own_start + sx as isize));
                let (south, north) = (row(&own.data, own_start - sy as isize), row(&own.data, own_start + sy as isize));
                let (below, above) = (row(&own.data, own_start - sz as isize), row(&own.data, own_start + sz as isize));
                let forcing = &terms.forcing.data[k * plane_len + j * nx..][..nx];
                for i in 0..nx {
                    let laplacian = laplacian_scale
                        * (west[i] + east[i] + south[i] + north[i] + below[i] + above[i] - 6.0 * uc0[i]);
                    out_row[i] += dt
                        * (terms.half_viscosity * laplacian - (1.5 * now[i] - 0.5 * convection_row[i])
                            + terms.uniform_force
                            + forcing[i]
                            - gradient[i]);
                }
                convection_row.copy_from_slice(&now);
            }
        },
    );
}

/// Row (0..nx, j, k) of a field.
fn field_row(field: &Field, j: usize, k: usize) -> &[f64] {
    &field.data[field.index(0, j, k)..][..field.shape[0]]
}

/// Component `c` of grad(p) on the faces of row (j, k) (j and k local to this rank's pencil)
/// of that component. On a far-field z boundary p is zero on the boundary face (ghost = -value); on a
/// wall the boundary faces of w are prescribed, so their gradient is never used (zero here).
fn pressure_gradient_row(grid: &Grid, terms: &ExplicitTerms, c: usize, j: usize, k: usize, out: &mut [f64]) {
    let [nx, _, nz] = grid.cells;
    let pressure = terms.pressure;
    let inverse_dx = 1.0 / grid.spacing;
    let centre = |k: usize| field_row(pressure, j, k);
    match c {
        0 => {
            let row = centre(k);
            out[0] = inverse_dx * (row[0] - row[nx - 1]);
            for i in 1..nx {
                out[i] = inverse_dx * (row[i] - row[i - 1]);
            }
        }
        1 => {
            let south = if j == 0 { &terms.pressure_south[k * nx..][..nx] } else { field_row(pressure, j - 1, k) };
            let row = centre(k);
            for i in 0..nx {
                out[i] = inverse_dx * (row[i] - south[i]);
            }
        }
        _ => {
            let periodic = grid.boundary_z == Boundary::Periodic;
            let global_k = grid.pencils.own().start + k;
            // Below the pencil's first face: the neighbour's plane (periodic z, or an inner rank).
            let below = match k {
                0 if periodic || global_k > 0 => Some(&terms.pressure_below[j * nx..][..nx]),
                0 => None,
                _ => Some(centre(k - 1)),
            };
            let above = (global_k < nz).then(|| centre(k));
            let far_field = grid.boundary_z == Boundary::FarField;
            for i in 0..nx {
                out[i] = match (above, below) {
                    (Some(above), Some(below)) => inverse_dx * (above[i] - below[i]),
                    (Some(above), None) if far_field => 2.0 * inverse_dx * above[i],
                    (None, Some(below)) if far_field => -2.0 * inverse_dx * below[i],
                    _ => 0.0,
                };
            }
        }
    }
}
