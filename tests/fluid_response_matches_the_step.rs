//! `FluidSolver::respond` is what the implicit coupling iterates on: the change a change of the
//! body force makes to the fluid step. The step is affine in the body force, so advancing with
//! a force f must give, to round-off, what advancing without it and then responding to f gives,
//! for every z boundary kind.

use squirm::config::{Boundary, InitialFlow};
use squirm::fluid::{FluidParameters, FluidSolver, FluidState};
use squirm::grid::{Field, Grid, VectorField};
use squirm::random::SplitMix64;

fn random_vector_field(grid: &Grid, seed: u64) -> VectorField {
    let mut random = SplitMix64(seed);
    let mut field = VectorField::zeros(grid);
    for component in &mut field.components {
        for value in &mut component.data {
            *value = 2.0 * random.uniform() - 1.0;
        }
    }
    field
}

fn max_abs_difference(a: &Field, b: &Field) -> f64 {
    a.data.iter().zip(&b.data).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn advance_with_a_force_equals_advance_then_respond() {
    for boundary in [Boundary::Periodic, Boundary::FarField, Boundary::Wall] {
        let cells = [8, 6, 10];
        let grid = Grid::new(cells, cells.map(|n| n as f64 * 0.25), boundary);
        let parameters = FluidParameters { reynolds: 2.0, dt: 0.01, body_force: [0.3, 0.0, 0.0] };
        let mut solver = FluidSolver::new(&grid, parameters);
        let mut start = FluidState::initial(&grid, InitialFlow::TaylorGreen);
        // Two steps first, so that p and H^{n-1} are not trivial.
        let force = random_vector_field(&grid, 7);
        solver.advance(&mut start, &force);
        solver.advance(&mut start, &force);

        let change = random_vector_field(&grid, 11);
        let mut forced = start.clone();
        solver.advance(&mut forced, &change);

        let mut responded = start.clone();
        solver.advance(&mut responded, &VectorField::zeros(&grid));
        let mut scratch = change.clone();
        solver.respond(&mut responded, &mut scratch);

        let velocity = (0..3)
            .map(|c| max_abs_difference(&forced.velocity.components[c], &responded.velocity.components[c]))
            .fold(0.0, f64::max);
        let pressure = max_abs_difference(&forced.pressure, &responded.pressure);
        eprintln!("{boundary:?}: velocity {velocity:e}, pressure {pressure:e}");
        assert!(velocity < 1e-12 && pressure < 1e-10, "{boundary:?}: velocity {velocity:e}, pressure {pressure:e}");
    }
}
