//! Gravity and the density ratio through the simulation: a heavy passive sphere (a squirmer
//! with B1 = 0, `squirmers.density_ratio` rho_r, `squirmers.gravity` g) settling in a periodic
//! simple-cubic array, against the drag of that array (REFERENCES.md: Zick & Homsy 1982, Sangani
//! & Acrivos 1982; the fixed-sphere version is tests/sphere_array_drag_matches_zick_homsy.rs).
//!
//! The fluid carries the back-flow force density f = -(rho_r - 1) V g / L^3 (the mean pressure
//! gradient of a suspension whose container holds it up), so no net force acts on the box and
//! its momentum stays zero: L^3 <u> + (rho_r - 1) V U = 0. In the frame of the sphere (inertial
//! at steady state, and the periodic problem is Galilean invariant) the fluid is driven through a
//! fixed array by f, so the superficial velocity there, <u> - U, obeys f L^3 = 6 pi mu a K (<u> -
//! U) with mu = 1/Re and K(phi) the array's drag coefficient. Together: the terminal velocity
//!
//!   U = (rho_r - 1) V g Re / (6 pi a K) / (1 + (rho_r - 1) V / L^3).
//!
//! Configuration as the coarse drag test: a/dx 4, L = 4 (phi = 0.065), Re 0.1, t = 3. Measured
//! (2026-12-15, 1.3 s): U = 0.962 of the value with the Sangani & Acrivos K (the drag test's K
//! is +2.9% high at this resolution), steady to 7e-4, no drift across g, box momentum 4e-14.
//! (With the implicit coupling: 1.030, its K -1.8% at this resolution.)
//! Tolerance 10%: a factor 2 in gravity or in rho_r - 1 doubles U.
//!
//! Checked against hand mutations of Eq. (25) in src/particles/forcing.rs (each reverted):
//! gravity doubled, and gravity on rho_r V instead of (rho_r - 1) V: the body's weight no longer
//! matches the back-flow, the box gains momentum (7.5, 0, -10 at t = 3) and U / predicted = 24
//! and still rising; both fail.

use squirm::config::Config;
use squirm::simulation::Simulation;

mod common;

const LENGTH: f64 = 4.0;
const DENSITY_RATIO: f64 = 2.0;
const REYNOLDS: f64 = 0.1;

fn settling(gravity: [f64; 3]) -> Simulation {
    let volume = 4.0 / 3.0 * std::f64::consts::PI;
    let back_flow: Vec<f64> = gravity.iter().map(|g| -(DENSITY_RATIO - 1.0) * volume * g / LENGTH.powi(3)).collect();
    let text = format!(
        r#"
[domain]
length = [{LENGTH}, {LENGTH}, {LENGTH}]
cells = [16, 16, 16]
boundary = ["periodic", "periodic", "periodic"]
[fluid]
re = {REYNOLDS}
body_force = [{}, {}, {}]
[time]
dt = 0.002
[squirmers]
b1 = 0.0
density_ratio = {DENSITY_RATIO}
gravity = [{}, {}, {}]
[[squirmers.list]]
position = [2.0, 2.0, 2.0]
orientation = [0.0, 0.0, 1.0]
"#,
        back_flow[0], back_flow[1], back_flow[2], gravity[0], gravity[1], gravity[2]
    );
    Simulation::new(&Config::from_toml_with_overrides(&text, &[]).expect("valid")).expect("builds")
}

#[test]
fn a_heavy_sphere_settles_at_the_hindered_terminal_velocity_of_the_array() {
    let gravity = [0.6, 0.0, -0.8];
    let mut simulation = settling(gravity);
    let speeds = common::record(&mut simulation, 1500, |s| {
        let u = s.state.bodies[0].rigid.velocity;
        0.6 * u[0] - 0.8 * u[2]
    });
    let steady = common::steady(&speeds, 0.2);
    let volume = 4.0 / 3.0 * std::f64::consts::PI;
    let k = common::sangani_acrivos(2.0 / LENGTH);
    let excess = (DENSITY_RATIO - 1.0) * volume;
    let predicted = excess * REYNOLDS / (6.0 * std::f64::consts::PI * k) / (1.0 + excess / LENGTH.powi(3));
    let body = &simulation.state.bodies[0];
    let across = 0.8 * body.rigid.velocity[0] + 0.6 * body.rigid.velocity[2];
    let mean = simulation.flow_diagnostics().mean_velocity;
    let momentum: Vec<f64> = (0..3).map(|a| LENGTH.powi(3) * mean[a] + excess * body.rigid.velocity[a]).collect();
    let ratio = steady.mean / predicted;
    eprintln!(
        "U = {:.6} (change {:+.2e}), predicted {predicted:.6} (K = {k:.4}), ratio {ratio:.4}; across g {across:.2e}; box momentum {momentum:?}",
        steady.mean, steady.change,
    );
    assert!(steady.change.abs() < 0.01 * steady.mean, "not steady: U changed by {}", steady.change);
    assert!((ratio - 1.0).abs() < 0.10, "terminal velocity {} against {predicted} (ratio {ratio})", steady.mean);
    assert!(across.abs() < 0.01 * steady.mean, "the sphere drifts across g at {across}");
    assert!(momentum.iter().all(|p| p.abs() < 1e-10), "the box gained momentum {momentum:?}");
}
