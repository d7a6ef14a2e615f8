//! Taylor-Green vortex decay against the exact Navier-Stokes solution (REFERENCES.md, "Fluid
//! solver"): kinetic energy E(t) = E(0) exp(-4 t / Re) in a periodic box of side 2 pi. Second-order
//! central differences must make the error fall about 4x per halving of dx.

use squirm::config::{Boundary, InitialFlow};
use squirm::fluid::{FluidParameters, FluidSolver, FluidState, diagnostics};
use squirm::grid::{Grid, VectorField};

fn energy_error(cells: usize, dt: f64, end_time: f64, reynolds: f64) -> (f64, f64) {
    let length = 2.0 * std::f64::consts::PI;
    let dx = length / cells as f64;
    let grid = Grid::new([cells, cells, 4], [length, length, 4.0 * dx], Boundary::Periodic);
    let parameters = FluidParameters { reynolds, dt, body_force: [0.0; 3] };
    let mut solver = FluidSolver::new(&grid, parameters);
    let mut state = FluidState::initial(&grid, InitialFlow::TaylorGreen);
    let forcing = VectorField::zeros(&grid);
    let initial = diagnostics::measure(&grid, &state, dt).kinetic_energy;
    let steps = (end_time / dt).round() as usize;
    for _ in 0..steps {
        solver.advance(&mut state, &forcing);
    }
    let measured = diagnostics::measure(&grid, &state, dt);
    let exact = initial * (-4.0 * steps as f64 * dt / reynolds).exp();
    ((measured.kinetic_energy - exact).abs() / exact, measured.max_divergence * dx / measured.max_speed)
}

#[test]
fn taylor_green_energy_decay_is_second_order() {
    // dt shrinks with dx^... fixed small dt so the O(dt^2) Crank-Nicolson error stays far below
    // the O(dx^2) spatial error at both resolutions.
    let (coarse, coarse_divergence) = energy_error(16, 0.002, 0.5, 1.0);
    let (fine, fine_divergence) = energy_error(32, 0.002, 0.5, 1.0);
    let ratio = coarse / fine;
    eprintln!("energy error 16^2: {coarse:e}, 32^2: {fine:e}, ratio {ratio}");
    // The leading error is 4 t dx^2/12 ~ 2.6e-2 at 16 cells; a 20% slack on the ratio 4 allows
    // the higher-order terms that are not yet negligible at 16 cells.
    assert!(coarse < 0.05, "coarse error {coarse}");
    assert!((3.2..4.8).contains(&ratio), "convergence ratio {ratio}, expected about 4");
    // Divergence after projection is round-off relative to max|u|/dx.
    assert!(coarse_divergence < 1e-12 && fine_divergence < 1e-12, "{coarse_divergence} {fine_divergence}");
}
