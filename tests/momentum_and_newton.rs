//! Momentum and Newton's second law, in both couplings (`forcing.coupling`).
//!
//! - With rho_r = 1, periodic boundaries and free squirmers only (colliding), nothing outside
//!   acts on fluid plus bodies, so the box-mean velocity (fictitious fluid included) stays at
//!   its initial value, zero, to round-off. Before the fix it drifted to 2e-4 U0 within a few
//!   hundred steps: Eq. (27) was applied point by point on a field the previous points had
//!   already corrected, and the points' centroid was not the body centre.
//! - For every body and step, the logged values obey rho_r V (U^{n+1} - U^n)/dt = F_H + F_C +
//!   (rho_r - 1) V g, to round-off (Eqs. 10 and 23 with the collision force of Eq. 4).

mod common;

use common::load_case;
use squirm::simulation::Simulation;

/// Three squirmers in a periodic box of 8 at a/dx 2: two head-on, in contact from the start,
/// and one turned against the grid.
fn case(coupling: &str, density_ratio: f64, gravity: [f64; 3]) -> Simulation {
    let overrides = [
        "domain.length=[8.0,8.0,8.0]".to_string(),
        "domain.cells=[16,16,16]".to_string(),
        "domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]".to_string(),
        "fluid.re=0.1".to_string(),
        "time.dt=0.01".to_string(),
        format!("forcing.coupling=\"{coupling}\""),
        "forcing.max_iterations=4".to_string(),
        format!("squirmers.density_ratio={density_ratio}"),
        format!("squirmers.gravity=[{},{},{}]", gravity[0], gravity[1], gravity[2]),
        "squirmers.list=[{position=[2.6,4.0,4.0],orientation=[1.0,0.0,0.0]},{position=[5.0,4.1,4.0],orientation=[-1.0,0.0,0.0]},{position=[4.0,4.0,6.5],orientation=[0.6,0.48,0.64]}]"
            .to_string(),
    ];
    let refs: Vec<&str> = overrides.iter().map(String::as_str).collect();
    Simulation::new(&load_case("runs/validation/squirmer_speed.toml", &refs)).expect("valid case")
}

#[test]
fn box_momentum_stays_zero_with_colliding_squirmers() {
    for coupling in ["explicit", "implicit"] {
        let mut simulation = case(coupling, 1.0, [0.0; 3]);
        let mut contacts = 0;
        for _ in 0..30 {
            simulation.step().expect("no blow-up");
            contacts += simulation.state.contacts;
            let mean = simulation.flow_diagnostics().mean_velocity;
            let largest = mean.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!(largest <= 1e-12, "{coupling}: box-mean velocity {mean:?} at step {}", simulation.state.step);
        }
        assert!(contacts > 0, "{coupling}: the squirmers never touched, so collisions were not tested");
    }
}

#[test]
fn every_body_obeys_newtons_second_law() {
    for (coupling, density_ratio, gravity) in [
        ("explicit", 1.0, [0.0; 3]),
        ("implicit", 1.0, [0.0; 3]),
        ("explicit", 1.5, [0.0, 0.0, -2.0]),
        ("implicit", 1.5, [0.0, 0.0, -2.0]),
    ] {
        let mut simulation = case(coupling, density_ratio, gravity);
        let dt = simulation.config.time.dt;
        let mut largest_collision = 0.0_f64;
        for _ in 0..20 {
            let before: Vec<[f64; 3]> = simulation.state.bodies.iter().map(|b| b.rigid.velocity).collect();
            simulation.step().expect("no blow-up");
            for (index, body) in simulation.state.bodies.iter().enumerate() {
                let volume = body.points.volume;
                let loads = &body.loads;
                largest_collision =
                    largest_collision.max(loads.force_collision.iter().fold(0.0, |m, v| m.max(v.abs())));
                for axis in 0..3 {
                    let inertia = density_ratio * volume * (body.rigid.velocity[axis] - before[index][axis]) / dt;
                    let forces = loads.force_hydro[axis]
                        + loads.force_collision[axis]
                        + (density_ratio - 1.0) * volume * gravity[axis];
                    let scale = inertia.abs().max(forces.abs()).max(1.0);
                    assert!(
                        (inertia - forces).abs() <= 1e-9 * scale,
                        "{coupling}, rho_r {density_ratio}: body {index} axis {axis} at step {}: rho V dU/dt = {inertia}, F_H + F_C + buoyancy = {forces}",
                        simulation.state.step
                    );
                }
            }
        }
        assert!(largest_collision > 0.0, "{coupling}: no collision force was exerted");
    }
}
