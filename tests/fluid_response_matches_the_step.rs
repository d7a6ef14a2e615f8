//! `FluidSolver::respond` is what the implicit coupling iterates on: the change a change of the
//! body force makes to the fluid step. The step is affine in the body force, so advancing with
//! a force f must give, to round-off, what advancing without it and then responding to f gives,
//! for every z boundary kind. The coupling splits the step: it begins it with u* on the planes
//! near the points only, iterates responses there, and finishes it on every plane with the
//! step's whole change of the force; that must be the step with the whole force, to round-off,
//! whatever the changes hold on the planes they are not read on. A periodic z's window (the
//! same operator as convolutions along z over the planes near, `spectral::window`) must give
//! the z stage's response to round-off.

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
    max_abs_difference_of(&a.data, &b.data)
}

/// The largest difference of any velocity component.
fn max_velocity_difference(a: &FluidState, b: &FluidState) -> f64 {
    (0..3).map(|c| max_abs_difference(&a.velocity.components[c], &b.velocity.components[c])).fold(0.0, f64::max)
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

        let velocity = max_velocity_difference(&forced, &responded);
        let pressure = max_abs_difference(&forced.pressure, &responded.pressure);
        eprintln!("{boundary:?}: velocity {velocity:e}, pressure {pressure:e}");
        assert!(velocity < 1e-12 && pressure < 1e-10, "{boundary:?}: velocity {velocity:e}, pressure {pressure:e}");
    }
}

/// `field` with every plane off `near` set to `value`.
fn off_the_planes(field: &VectorField, near: &[bool], value: f64) -> VectorField {
    let mut field = field.clone();
    for component in &mut field.components {
        let plane_len = component.plane_len();
        for (k, plane) in component.data.chunks_mut(plane_len).enumerate() {
            if !near.get(k).copied().unwrap_or(false) {
                plane.fill(value);
            }
        }
    }
    field
}

fn sum(a: &VectorField, b: &VectorField) -> VectorField {
    let mut total = a.clone();
    for (component, other) in total.components.iter_mut().zip(&b.components) {
        component.data.iter_mut().zip(&other.data).for_each(|(x, y)| *x += y);
    }
    total
}

#[test]
fn the_step_begun_near_the_points_responded_to_and_finished_is_the_step_with_the_whole_force() {
    // Every z closure, its z stage near the points; and a periodic z of 32 planes, its window.
    let cases = [(Boundary::Periodic, 10), (Boundary::FarField, 10), (Boundary::Wall, 10), (Boundary::Periodic, 32)];
    for (boundary, nz) in cases {
        let cells = [8, 6, nz];
        let grid = Grid::new(cells, cells.map(|n| n as f64 * 0.25), boundary);
        let parameters = FluidParameters { reynolds: 2.0, dt: 0.01, body_force: [0.0; 3] };
        let mut solver = FluidSolver::new(&grid, parameters);
        let mut start = FluidState::initial(&grid, InitialFlow::TaylorGreen);
        let force = random_vector_field(&grid, 3);
        solver.advance(&mut start, &force);
        // Two changes on planes 3-6 of every component, the mask planes 2-7.
        let near: Vec<bool> = (0..=nz).map(|k| (2..8).contains(&k)).collect();
        let changes = [5, 9].map(|seed| {
            let planes: Vec<bool> = (0..=nz).map(|k| (3..7).contains(&k)).collect();
            off_the_planes(&random_vector_field(&grid, seed), &planes, 0.0)
        });
        let total = sum(&changes[0], &changes[1]);

        let mut advanced = start.clone();
        solver.advance(&mut advanced, &force);
        let mut whole = start.clone();
        solver.advance(&mut whole, &sum(&force, &total));

        let mut parts = start.clone();
        solver.advance_near(&mut parts, &force, &near);
        for (c, (after, reference)) in parts.velocity.components.iter().zip(&advanced.velocity.components).enumerate() {
            let plane_len = after.plane_len();
            for (k, (after, reference)) in
                after.data.chunks(plane_len).zip(reference.data.chunks(plane_len)).enumerate()
            {
                if near[k] {
                    assert_eq!(after, reference, "{boundary:?}: component {c}, plane {k} near must be u*");
                }
            }
        }
        // What the changes hold off the planes near must not be read.
        for change in &changes {
            solver.respond_near(&mut parts, &mut off_the_planes(change, &near, f64::NAN), &near);
        }
        let near_difference = (0..3)
            .map(|c| {
                let (after, reference) = (&parts.velocity.components[c], &whole.velocity.components[c]);
                let plane_len = after.plane_len();
                let planes = after.data.chunks(plane_len).zip(reference.data.chunks(plane_len));
                planes
                    .enumerate()
                    .filter(|(k, _)| near[*k])
                    .map(|(_, (a, b))| max_abs_difference_of(a, b))
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        assert!(near_difference < 1e-12, "{boundary:?}: u near after the responses differs by {near_difference:e}");
        solver.finish_step(&mut parts, &mut off_the_planes(&total, &near, f64::NAN), &near);
        let velocity = max_velocity_difference(&parts, &whole);
        let pressure = max_abs_difference(&parts.pressure, &whole.pressure);
        eprintln!("{boundary:?}: finished step against the whole one: velocity {velocity:e}, pressure {pressure:e}");
        assert!(velocity < 1e-12 && pressure < 1e-10, "{boundary:?}: velocity {velocity:e}, pressure {pressure:e}");
    }
}

fn max_abs_difference_of(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn the_window_near_the_points_is_the_z_stage_to_round_off() {
    // Periodic z of 32 planes: the window takes a few planes near (planes 10-15, a band across
    // the periodic seam, and two bands apart), the z stage a wide band (planes 4-27).
    let cells = [8, 6, 32];
    let grid = Grid::new(cells, cells.map(|n| n as f64 * 0.25), Boundary::Periodic);
    let parameters = FluidParameters { reynolds: 0.5, dt: 0.01, body_force: [0.0; 3] };
    let wide: Vec<usize> = (4..28).collect();
    let bands: [&[usize]; 4] = [&[10, 11, 12, 13, 14, 15], &[29, 30, 31, 0, 1, 2], &[3, 4, 5, 9, 10], &wide];
    for planes in bands {
        let near: Vec<bool> = (0..cells[2]).map(|k| planes.contains(&k)).collect();
        let mut solver = FluidSolver::new(&grid, parameters.clone());
        let mut start = FluidState::initial(&grid, InitialFlow::TaylorGreen);
        solver.advance(&mut start, &random_vector_field(&grid, 3));
        let change = off_the_planes(&random_vector_field(&grid, 5), &near, 0.0);
        let mut whole = start.clone();
        solver.respond(&mut whole, &mut change.clone());
        let mut parts = start.clone();
        solver.respond_near(&mut parts, &mut off_the_planes(&change, &near, f64::NAN), &near);
        let mut largest: f64 = 0.0;
        let mut response: f64 = 0.0;
        for c in 0..3 {
            let (after, reference, before) =
                (&parts.velocity.components[c], &whole.velocity.components[c], &start.velocity.components[c]);
            let plane_len = after.plane_len();
            for (k, &is_near) in near.iter().enumerate() {
                let range = k * plane_len..(k + 1) * plane_len;
                for ((a, r), b) in
                    after.data[range.clone()].iter().zip(&reference.data[range.clone()]).zip(&before.data[range])
                {
                    if is_near {
                        largest = largest.max((a - r).abs());
                        response = response.max((r - b).abs());
                    } else {
                        assert_eq!(a, b, "planes {planes:?}: component {c}, plane {k} is not near and must be left");
                    }
                }
            }
        }
        eprintln!("planes {planes:?}: near differs from whole by {largest:e}, the response being {response:e}");
        assert!(response > 1e-4, "planes {planes:?}: a response to test against ({response:e})");
        assert!(largest <= 1e-13 * response, "planes {planes:?}: {largest:e} against a response of {response:e}");
    }
}
