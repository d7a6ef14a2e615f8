//! Issue 9: at the paper's own resolution and time step (a/dx 5, Re 0.01, dt 0.002: viscous
//! number 5) the implicit coupling holds the rigid-body constraint within every
//! step, so a squirmer starting from rest reaches its speed in a few steps (the physical time
//! scale a^2 Re is 5 steps), where the paper's explicit scheme is still 25% slow after hundreds.
//! Configuration: runs/validation/paper_regime_speed.toml in a box of 6.4 (32^3 cells), whose
//! periodic images slow a swimmer by 1.1 V/L^3 = 1.8% (docs/validation.md).
//!
//! Measured (2026-12-15): implicit U/U0 = 0.9827 at step 30 (box-corrected 1.0003), changing by
//! +0.41% over the last 10 steps (the start-up transient at Re 0.01 and the grid crossing),
//! lateral speed and |omega| at round-off (7e-16, 5e-16: the mirrored shells); explicit 0.651 at
//! step 30. Since the point response is assembled from six fluid responses (2026-12-22) the
//! lateral speed and |omega| are 1.2e-8 and 2.8e-9: the assembled K is mirror-symmetric only to
//! round-off, and the iteration, which stops at the tolerance, does not remove what grows from
//! it. Checked to fail: with the active stretch removed (s = 1) the box-corrected U/U0
//! reads 0.709.

mod common;

use squirm::config::Coupling;
use squirm::geometry::{dot, norm, scale, sub};

const BOX: [&str; 3] = [
    "domain.length=[6.4,6.4,6.4]",
    "domain.cells=[32,32,32]",
    "squirmers.list=[{position=[3.2,3.2,3.2],orientation=[0.0,0.0,1.0]}]",
];

fn run(coupling: &str, steps: u64) -> (Vec<f64>, squirm::simulation::Simulation) {
    let mut overrides: Vec<String> = BOX.iter().map(|s| s.to_string()).collect();
    overrides.push(format!("forcing.coupling=\"{coupling}\""));
    let mut simulation = common::simulation("paper_regime_speed.toml", &overrides);
    let mut speeds = Vec::new();
    for _ in 0..steps {
        simulation.step().expect("the run stays healthy");
        if simulation.config.forcing.coupling == Coupling::Implicit {
            let report = simulation.coupling;
            assert!(
                report.residual <= simulation.config.forcing.tolerance,
                "step {}: residual {} after {} iterations",
                simulation.state.step,
                report.residual,
                report.iterations
            );
        }
        speeds.push(common::swimming_speed(&simulation) / (2.0 * simulation.config.squirmers.b1 / 3.0));
    }
    (speeds, simulation)
}

#[test]
fn a_squirmer_reaches_its_speed_within_thirty_steps() {
    let (speeds, simulation) = run("implicit", 30);
    let speed = common::unbounded(speeds[29], 6.4);
    let change = speeds[29] / speeds[19] - 1.0;
    let body = simulation.squirmers().next().unwrap();
    let e = body.orientation();
    let v = body.rigid.velocity;
    let along = dot(v, e);
    let lateral = norm(sub(v, scale(e, along))) / along;
    let omega = norm(body.rigid.angular_velocity);
    eprintln!(
        "implicit: U/U0 {:.4} at step 30 (box-corrected {speed:.4}), change over the last 10 steps {change:+.2e}, lateral/U {lateral:.1e}, |omega| {omega:.1e}",
        speeds[29]
    );
    assert!((speed - 1.0).abs() < 0.03, "box-corrected U/U0 = {speed}");
    assert!(change.abs() < 0.005, "still changing: {change}");
    assert!(lateral < 1e-6 && omega < 1e-6, "lateral/U {lateral}, |omega| {omega}");
}

#[test]
fn the_explicit_scheme_is_still_slow_there() {
    // The paper's scheme, kept selectable: after 30 steps it is far from its speed (0.66).
    let (speeds, _) = run("explicit", 30);
    eprintln!("explicit: U/U0 {:.4} at step 30", speeds[29]);
    assert!(speeds[29] < 0.8, "U/U0 = {}", speeds[29]);
}
