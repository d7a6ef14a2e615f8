//! Experiment (not for main): conditioning and sub-cell sensitivity of the point response K.
use nalgebra::{DMatrix, SymmetricEigen};
use squirm::config::{Boundary, InitialFlow};
use squirm::fluid::{FluidParameters, FluidSolver, FluidState};
use squirm::grid::{Grid, VectorField};
use squirm::particles::{collocation, delta};

fn env(name: &str, default: f64) -> f64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn response(grid: &Grid, solver: &mut FluidSolver, positions: &[[f64; 3]]) -> DMatrix<f64> {
    let n = 3 * positions.len();
    let mut k = DMatrix::<f64>::zeros(n, n);
    for (j, p) in positions.iter().enumerate() {
        for c in 0..3 {
            let mut state = FluidState::initial(grid, InitialFlow::Rest);
            let mut forcing = VectorField::zeros(grid);
            let mut amount = [0.0; 3];
            amount[c] = 1.0;
            delta::spread(grid, &mut forcing, *p, amount);
            solver.respond(&mut state, &mut forcing);
            for (i, q) in positions.iter().enumerate() {
                let u = delta::interpolate(grid, &state.velocity, *q);
                for d in 0..3 {
                    k[(3 * i + d, 3 * j + c)] = u[d];
                }
            }
        }
    }
    k
}

#[test]
#[ignore]
fn point_response_conditioning() {
    let dx = 0.2;
    let cells = env("CELLS", 24.0) as usize;
    let length = cells as f64 * dx;
    let grid = Grid::new([cells; 3], [length; 3], Boundary::Periodic);
    let parameters = FluidParameters { reynolds: env("RE", 0.01), dt: env("DT", 0.002), body_force: [0.0; 3] };
    let dt = parameters.dt;
    let mut solver = FluidSolver::new(&grid, parameters);
    let points = collocation::sphere(1.0, env("SPACING", 1.2) * dx, env("RETRACTION", 0.32) * dx);
    println!("points {}", points.offsets.len());
    let shift = env("SHIFT", 0.5);
    let mut ks = Vec::new();
    for offset in [0.0, shift] {
        let centre = [0.5 * length + offset * dx, 0.5 * length + 0.37 * offset * dx, 0.5 * length + 0.71 * offset * dx];
        let positions: Vec<[f64; 3]> = points.offsets.iter().map(|r| [centre[0] + r[0], centre[1] + r[1], centre[2] + r[2]]).collect();
        let k = response(&grid, &mut solver, &positions);
        let sym = (&k + k.transpose()) * 0.5;
        let eig = SymmetricEigen::new(sym.clone());
        let mut values: Vec<f64> = eig.eigenvalues.iter().copied().collect();
        values.sort_by(|a, b| b.partial_cmp(a).unwrap());
        let top = values[0];
        let below = |f: f64| values.iter().filter(|v| **v < f * top).count();
        // K W/dt: force density lambda times volume W spread; here unit amounts, so K*W/dt with W = volume share.
        let w = points.volumes[0];
        println!(
            "offset {offset}: top K W/dt {:.3e}  min/top {:.2e}  below 1e-1 {} 1e-2 {} 1e-3 {} of {}",
            top * w / dt,
            values[values.len() - 1] / top,
            below(1e-1),
            below(1e-2),
            below(1e-3),
            values.len()
        );
        let q: Vec<String> = [0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 1.0]
            .iter()
            .map(|f| format!("{:.1e}", values[((values.len() - 1) as f64 * f) as usize] / top))
            .collect();
        println!("  quantiles {}", q.join(" "));
        ks.push(sym);
    }
    let diff = (&ks[1] - &ks[0]).norm() / ks[0].norm();
    // Preconditioned spectrum: eigenvalues of K0^{-1/2} K1 K0^{-1/2}, K0 floored at 1e-8 of its top.
    let e0 = SymmetricEigen::new(ks[0].clone());
    let top = e0.eigenvalues.max();
    let inv_sqrt = DMatrix::from_diagonal(&e0.eigenvalues.map(|v| 1.0 / v.max(1e-8 * top).sqrt()));
    let m = &e0.eigenvectors * inv_sqrt * e0.eigenvectors.transpose();
    let pre = &m * &ks[1] * &m;
    let pe = SymmetricEigen::new((&pre + pre.transpose()) * 0.5);
    let mut v: Vec<f64> = pe.eigenvalues.iter().copied().collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = v.len();
    println!(
        "|K1-K0|/|K0| {:.3e}; K0^-1 K1 eigenvalues: min {:.3e} 1% {:.3e} 10% {:.3e} median {:.3e} 90% {:.3e} max {:.3e}",
        diff, v[0], v[n / 100], v[n / 10], v[n / 2], v[9 * n / 10], v[n - 1]
    );
}
