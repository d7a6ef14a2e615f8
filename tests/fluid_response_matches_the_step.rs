//! `FluidSolver::respond` is what the implicit coupling iterates on: the change a change of the
//! body force makes to the fluid step. The step is affine in the body force, so advancing with
//! a force f must give, to round-off, what advancing without it and then responding to f gives,
//! for every z boundary kind. The coupling computes that response in two parts, near the
//! points (where it iterates) and beyond them (once a step): together they must be the whole
//! response, whatever the change holds on the planes it is not read on: bit for bit where the z
//! stage computes the response near, to round-off where a periodic z's window does (the same
//! operator as convolutions along z over the planes near, `spectral::window`).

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

#[test]
fn the_response_near_and_beyond_is_the_whole_response_bit_for_bit() {
    for boundary in [Boundary::Periodic, Boundary::FarField, Boundary::Wall] {
        let cells = [8, 6, 10];
        let grid = Grid::new(cells, cells.map(|n| n as f64 * 0.25), boundary);
        let parameters = FluidParameters { reynolds: 2.0, dt: 0.01, body_force: [0.0; 3] };
        let mut solver = FluidSolver::new(&grid, parameters);
        let mut start = FluidState::initial(&grid, InitialFlow::TaylorGreen);
        solver.advance(&mut start, &random_vector_field(&grid, 3));
        // A change on planes 3-6 of every component, and the mask of planes 2-7.
        let near: Vec<bool> = (0..=cells[2]).map(|k| (2..8).contains(&k)).collect();
        let mut change = random_vector_field(&grid, 5);
        for component in &mut change.components {
            let plane_len = component.plane_len();
            for (k, plane) in component.data.chunks_mut(plane_len).enumerate() {
                if !(3..7).contains(&k) {
                    plane.fill(0.0);
                }
            }
        }
        let mut whole = start.clone();
        solver.respond(&mut whole, &mut change.clone());

        // What the planes outside the mask hold must not be read.
        let mut unread = change.clone();
        for component in &mut unread.components {
            let plane_len = component.plane_len();
            for (k, plane) in component.data.chunks_mut(plane_len).enumerate() {
                if !near[k] {
                    plane.fill(f64::NAN);
                }
            }
        }
        let mut parts = start.clone();
        solver.respond_near(&mut parts, &mut unread.clone(), &near);
        assert_eq!(parts.pressure, start.pressure, "{boundary:?}: the response near must leave p");
        for (c, (after, before)) in parts.velocity.components.iter().zip(&start.velocity.components).enumerate() {
            let plane_len = after.plane_len();
            let planes = after.data.chunks(plane_len).zip(before.data.chunks(plane_len));
            for (k, (after, before)) in planes.enumerate() {
                assert_eq!(after == before, !near[k], "{boundary:?}: component {c}, plane {k}");
            }
        }
        solver.respond_beyond(&mut parts, &mut unread, &near);
        let velocity = (0..3)
            .map(|c| max_abs_difference(&parts.velocity.components[c], &whole.velocity.components[c]))
            .fold(0.0, f64::max);
        let pressure = max_abs_difference(&parts.pressure, &whole.pressure);
        assert!(parts == whole, "{boundary:?}: near and beyond together differ by {velocity:e} (u), {pressure:e} (p)");
    }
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
        let mut change = random_vector_field(&grid, 5);
        for component in &mut change.components {
            let plane_len = component.plane_len();
            for (k, plane) in component.data.chunks_mut(plane_len).enumerate() {
                if !near[k] {
                    plane.fill(0.0);
                }
            }
        }
        let mut whole = start.clone();
        solver.respond(&mut whole, &mut change.clone());
        let mut unread = change.clone();
        for component in &mut unread.components {
            let plane_len = component.plane_len();
            for (k, plane) in component.data.chunks_mut(plane_len).enumerate() {
                if !near[k] {
                    plane.fill(f64::NAN);
                }
            }
        }
        let mut parts = start.clone();
        solver.respond_near(&mut parts, &mut unread, &near);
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
