//! Convection checked against an exact Navier-Stokes solution in which the nonlinear term carries
//! a pattern: a uniform flow U plus a decaying shear wave whose amplitude is perpendicular to its
//! wave vector k,
//!
//!   u(x, t) = U + (a sin(theta) + b cos(theta)) exp(-|k|^2 t / Re),  theta = k . (x - U t),
//!   a . k = b . k = 0,  p = const.
//!
//! Then div u = 0 and (u . grad) u = (U . k) (a cos theta - b sin theta) e^(...), which exactly
//! cancels the time derivative of the travelling phase, leaving du/dt|_(moving) = lap(u)/Re. (This is
//! the elementary "Galilean-boosted shear wave"; any textbook with Galilean invariance of NS, e.g.
//! Pope, *Turbulent Flows*, Sec. 2.9.) The answer depends on the convection term: without it the
//! wave stays put, with a flipped sign it travels at -U. The wave vector is (1, 1, 1) (all three
//! components and all three flux directions of the divergence form take part), the mean flow
//! (1, 0.5, 0.25), and the wave is carried a phase of k . U t = 1.75 rad.
//!
//! With dt proportional to dx (CFL 0.1) the whole scheme (central differences, AB2 + CN, the
//! forward-Euler first step) is second order, so the error must fall about 4x from 16^3 to 32^3.
//!
//! Measured: relative error 2.6e-2 at 16^3, 6.7e-3 at 32^3 (ratio 3.94), 0.3 s.
//!
//! Checked against hand mutations of `src/fluid/operators.rs` (each reverted):
//! - convection sign flipped (`out_row[i] += minus - plus`): error 1.29 at 16^3, ratio 1.0, fails;
//! - convection removed (H scaled by 0): error 0.98, ratio 1.0, fails;
//! - AB2 replaced by forward Euler (`1.0 * now - 0.0 * before`): error 4.7e-2, ratio 2.3 (first
//!   order), fails both bounds.

use squirm::config::{Boundary, InitialFlow};
use squirm::fluid::{FluidParameters, FluidSolver, FluidState};
use squirm::grid::{Grid, VELOCITY_LOCATIONS, VectorField};

const REYNOLDS: f64 = 10.0;
const MEAN: [f64; 3] = [1.0, 0.5, 0.25];
const WAVE: [f64; 3] = [1.0, 1.0, 1.0];
/// Amplitudes perpendicular to WAVE.
const A: [f64; 3] = [0.3, -0.3, 0.0];
const B: [f64; 3] = [0.1, 0.1, -0.2];
const END_TIME: f64 = 1.0;

fn exact(x: [f64; 3], t: f64) -> [f64; 3] {
    let k2: f64 = WAVE.iter().map(|k| k * k).sum();
    let theta: f64 = (0..3).map(|d| WAVE[d] * (x[d] - MEAN[d] * t)).sum();
    let decay = (-k2 * t / REYNOLDS).exp();
    std::array::from_fn(|c| MEAN[c] + (A[c] * theta.sin() + B[c] * theta.cos()) * decay)
}

fn set_velocity(grid: &Grid, velocity: &mut VectorField, t: f64) {
    for (c, location) in VELOCITY_LOCATIONS.iter().enumerate() {
        let field = &mut velocity.components[c];
        let [nx, ny, nz] = field.shape;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let index = field.index(i, j, k);
                    field.data[index] = exact(grid.node_position(*location, [i, j, k]), t)[c];
                }
            }
        }
    }
}

/// Max |u - u_exact| over all faces at END_TIME, relative to the wave amplitude at that time.
fn error(cells: usize) -> f64 {
    let length = 2.0 * std::f64::consts::PI;
    let dx = length / cells as f64;
    let dt = 0.1 * dx;
    let steps = (END_TIME / dt).round() as usize;
    let grid = Grid::new([cells; 3], [length; 3], Boundary::Periodic);
    let mut solver = FluidSolver::new(&grid, FluidParameters { reynolds: REYNOLDS, dt, body_force: [0.0; 3] });
    let mut state = FluidState::initial(&grid, InitialFlow::Rest);
    set_velocity(&grid, &mut state.velocity, 0.0);
    let forcing = VectorField::zeros(&grid);
    for _ in 0..steps {
        solver.advance(&mut state, &forcing);
    }
    let mut expected = VectorField::zeros(&grid);
    set_velocity(&grid, &mut expected, steps as f64 * dt);
    let worst = state
        .velocity
        .components
        .iter()
        .zip(&expected.components)
        .flat_map(|(u, e)| u.data.iter().zip(&e.data).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f64::max);
    let k2: f64 = WAVE.iter().map(|k| k * k).sum();
    let amplitude = (A.iter().chain(&B).map(|a| a * a).sum::<f64>()).sqrt() * (-k2 * END_TIME / REYNOLDS).exp();
    worst / amplitude
}

#[test]
fn mean_flow_carries_the_shear_wave_at_second_order() {
    let coarse = error(16);
    let fine = error(32);
    let ratio = coarse / fine;
    eprintln!("relative error 16^3: {coarse:e}, 32^3: {fine:e}, ratio {ratio}");
    assert!(coarse < 0.035, "coarse error {coarse}");
    assert!((3.3..4.8).contains(&ratio), "convergence ratio {ratio}, expected about 4");
}
