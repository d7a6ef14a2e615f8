//! Torque on a sphere turned at a fixed rate in a simple-cubic periodic array, against Hofmann
//! et al. (1999): T / (8 pi mu a^3 Omega) = 1 / (1 - phi - 1.95708 phi^(10/3)); phi = 0.0654 here
//! (box 4 a), reference 1.0703. Case: runs/validation/rotating_sphere.toml (mu = 1/Re = 10,
//! Omega = 1, viscous number dt/(Re dx^2) = 0.4). Measured: K = 1.036 / 1.063 / 1.071 at
//! a/dx = 4 / 8 / 16 (-3.2 / -0.7 / +0.07%), steady to 0.1% over the last 20% of the run.

mod common;

use common::{load_case, steady};
use squirm::simulation::Simulation;

const CASE: &str = "runs/validation/rotating_sphere.toml";

fn torque_coefficient(overrides: &[&str]) -> (f64, f64) {
    let config = load_case(CASE, overrides);
    let mu = 1.0 / config.fluid.re;
    let omega = config.obstacles[0].spin[2];
    let mut simulation = Simulation::new(&config).unwrap();
    let mut values = Vec::new();
    for _ in 0..config.time.steps {
        simulation.step().unwrap();
        let torque = simulation.state.bodies[0].loads.torque_hydro[2];
        values.push(-torque / (8.0 * std::f64::consts::PI * mu * omega));
    }
    let result = steady(&values, 0.2);
    (result.mean, result.change)
}

fn hofmann(phi: f64) -> f64 {
    1.0 / (1.0 - phi - 1.95708 * phi.powf(10.0 / 3.0))
}

const PHI: f64 = 4.0 / 3.0 * std::f64::consts::PI / 64.0;

#[test]
fn rotating_sphere_torque_at_a_over_dx_8() {
    // The kernel smooths the surface by about a cell: 2% at a/dx = 8 in the paper's explicit
    // scheme (measured -0.7%). The implicit scheme's retraction (0.44 dx) was calibrated on the
    // drag of a translating sphere (+-0.2%); the torque of a turning one comes out 2.9% low
    // (measured K = 1.0397), so its bound is 4% (docs/validation.md).
    let reference = hofmann(PHI);
    for (coupling, bound) in [("explicit", 0.02), ("implicit", 0.04)] {
        let (k, change) = torque_coefficient(&[&format!("forcing.coupling=\"{coupling}\"")]);
        eprintln!("{coupling}, a/dx 8: K = {k}, reference {reference}, change over the last window {change:e}");
        assert!(change.abs() < 2e-3, "{coupling}: not steady: change {change}");
        assert!((k / reference - 1.0).abs() < bound, "{coupling}: K = {k}, Hofmann {reference}");
    }
}

#[test]
#[ignore = "long: about 3 minutes; cargo test --release --test rotating_sphere_matches_hofmann -- --ignored"]
fn rotating_sphere_torque_converges_with_resolution() {
    // The explicit scheme's convergence (the implicit one is calibrated at a/dx 5-8 only).
    let explicit = "forcing.coupling=\"explicit\"";
    let coarse = torque_coefficient(&["domain.cells=[16,16,16]", "time.dt=0.0025", "time.steps=1000", explicit]).0;
    let fine = torque_coefficient(&["domain.cells=[64,64,64]", "time.dt=0.00015625", "time.steps=3000", explicit]).0;
    let reference = hofmann(PHI);
    let (coarse_error, fine_error) = ((coarse / reference - 1.0).abs(), (fine / reference - 1.0).abs());
    assert!(fine_error < coarse_error, "error must fall with resolution: {coarse_error} -> {fine_error}");
    assert!(fine_error < 0.005, "a/dx 16: K = {fine}, Hofmann {reference}");
}
