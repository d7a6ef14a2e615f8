//! Global measures of the flow, each a fixed-order reduction (`reduce`), so they are bitwise the
//! same whatever the thread count.

use crate::grid::{Field, Grid, Location};
use crate::reduce::{max_by, sum_by};

use super::FluidState;

/// Health of the flow after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowDiagnostics {
    /// 0.5 * integral of u.u over the box (MAC quadrature: each component on its own nodes).
    pub kinetic_energy: f64,
    /// max over cells of |div u|.
    pub max_divergence: f64,
    /// dt * (max|u| + max|v| + max|w|) / dx, a bound on the advective Courant number.
    pub cfl: f64,
    /// Box average of each component.
    pub mean_velocity: [f64; 3],
    /// max over all nodes of |u_c|, the velocity scale for a relative divergence.
    pub max_speed: f64,
}

/// Quadrature weight of node plane `k` of a component: non-periodic w has half cells on the two
/// boundary faces (trapezoidal rule along z).
fn plane_weight(grid: &Grid, location: Location, k: usize, planes: usize) -> f64 {
    if location == Location::FaceZ && !grid.z_periodic() && (k == 0 || k + 1 == planes) { 0.5 } else { 1.0 }
}

fn weighted_sum(grid: &Grid, field: &Field, location: Location, term: impl Fn(f64) -> f64 + Sync) -> f64 {
    let plane = field.plane_len();
    let planes = field.shape[2];
    sum_by(field.data.len(), |n| plane_weight(grid, location, n / plane, planes) * term(field.data[n]))
}

fn max_abs(field: &Field) -> f64 {
    max_by(field.data.len(), |n| field.data[n].abs())
}

/// The discrete divergence of cell `n` (x fastest), as the projection's divergence operator computes it, without
/// a field to hold it: diagnostics at the logging cadence then allocate nothing.
fn divergence_at(grid: &Grid, velocity: &[Field; 3], n: usize) -> f64 {
    let [nx, ny, _] = grid.cells;
    let (i, j, k) = (n % nx, (n / nx) % ny, n / (nx * ny));
    let [u, v, w] = velocity;
    let i_up = if i + 1 < nx { i + 1 } else { 0 };
    let j_up = if j + 1 < ny { j + 1 } else { 0 };
    let k_up = if k + 1 < w.shape[2] { k + 1 } else { 0 };
    (1.0 / grid.spacing)
        * ((u.data[u.index(i_up, j, k)] - u.data[u.index(i, j, k)])
            + (v.data[v.index(i, j_up, k)] - v.data[v.index(i, j, k)])
            + (w.data[w.index(i, j, k_up)] - w.data[w.index(i, j, k)]))
}

/// Measure the flow of `state`.
pub fn measure(grid: &Grid, state: &FluidState, dt: f64) -> FlowDiagnostics {
    let volume = grid.cell_volume();
    let box_volume: f64 = grid.length.iter().product();
    let locations = crate::grid::VELOCITY_LOCATIONS;
    let components = &state.velocity.components;
    let mut kinetic = 0.0;
    let mut mean_velocity = [0.0; 3];
    let mut maxima = [0.0; 3];
    for c in 0..3 {
        kinetic += weighted_sum(grid, &components[c], locations[c], |u| u * u);
        mean_velocity[c] = weighted_sum(grid, &components[c], locations[c], |u| u) * volume / box_volume;
        maxima[c] = max_abs(&components[c]);
    }
    FlowDiagnostics {
        kinetic_energy: 0.5 * kinetic * volume,
        max_divergence: max_by(grid.cell_count(), |n| divergence_at(grid, components, n).abs()),
        cfl: dt * (maxima[0] + maxima[1] + maxima[2]) / grid.spacing,
        mean_velocity,
        max_speed: maxima[0].max(maxima[1]).max(maxima[2]),
    }
}
