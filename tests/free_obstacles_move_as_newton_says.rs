//! Free obstacles (`motion = "free"`) move as Newton says.
//!
//! - Pushed by the flow: a neutrally buoyant free sphere in a periodic box whose fluid is driven
//!   by a uniform body force f accelerates with the fluid, U = f t, to round-off (nothing
//!   disturbs a uniformly accelerated fluid that carries a body of its own density).
//! - Pushed by a known force: a free sphere of density ratio rho_r under gravity g. The whole
//!   box gains momentum at exactly the external force: d/dt [L^3 <u> + (rho_r - 1) V U] =
//!   (rho_r - 1) V g (the fictitious fluid inside the body is in the box mean, the body's
//!   excess mass carries U). And the body starts to fall with its added mass: from rest, its
//!   first acceleration is (rho_r - 1) g / (rho_r + C_m), C_m = 1/2 for a sphere in unbounded
//!   fluid, raised by the periodic images as (1 + 2 phi)/(1 - phi) (Zuber 1964).
//! - In a monolayer a free obstacle keeps to the mid-plane and turns about z only.
//!
//! Checked against hand mutations (2026-12-15, each reverted):
//! - gravity doubled in Eq. (25) (src/particles/forcing.rs): the box momentum differs, C_m =
//!   -0.18 and -0.93; fails;
//! - gravity on rho_r V instead of (rho_r - 1) V in Eq. (25): C_m = -0.62 and -0.23 and the
//!   momentum differs; fails;
//! - the body mass doubled (2 rho_r V in Eq. 25): all three sphere tests fail;
//! - a free obstacle in a monolayer made `Mobility::Free` (src/particles/placement.rs): the
//!   wedge leaves the plane at step 2; fails.

mod common;

use squirm::config::Config;
use squirm::simulation::Simulation;

/// A free sphere of radius 1.5 (a/dx 3) in a periodic box of 8 (phi = 0.028), Re 10, fluid at rest.
fn free_sphere(re: f64, coupling: &str, density_ratio: f64, gravity: [f64; 3], body_force: [f64; 3]) -> Simulation {
    let text = format!(
        r#"
[domain]
length = [8.0, 8.0, 8.0]
cells = [16, 16, 16]
boundary = ["periodic", "periodic", "periodic"]
[fluid]
re = {re}
body_force = [{}, {}, {}]
[time]
dt = 0.005
[forcing]
coupling = "{coupling}"
[squirmers]
gravity = [{}, {}, {}]
[[obstacles]]
shape = "sphere"
center = [4.0, 4.0, 4.0]
radius = 1.5
motion = "free"
density_ratio = {density_ratio}
"#,
        body_force[0], body_force[1], body_force[2], gravity[0], gravity[1], gravity[2]
    );
    Simulation::new(&Config::from_toml_with_overrides(&text, &[]).expect("valid")).expect("builds")
}

const DT: f64 = 0.005;

#[test]
fn a_neutrally_buoyant_free_sphere_moves_with_the_driven_fluid() {
    let force = [0.3, -0.2, 0.1];
    for coupling in ["explicit", "implicit"] {
        let mut simulation = free_sphere(10.0, coupling, 1.0, [0.0; 3], force);
        for _ in 0..40 {
            simulation.step().expect("the run stays healthy");
            let time = simulation.state.time;
            let rigid = &simulation.state.bodies[0].rigid;
            for (axis, (velocity, force)) in rigid.velocity.iter().zip(force).enumerate() {
                let expected = force * time;
                assert!(
                    (velocity - expected).abs() < 1e-9,
                    "{coupling}: U[{axis}] = {velocity} at t = {time}, f t = {expected}"
                );
            }
            let spin = rigid.angular_velocity;
            assert!(spin.iter().all(|w| w.abs() < 1e-9), "{coupling}: omega = {spin:?}");
        }
        // It really travelled, each step by dt U^{n+1} (Eq. 29): x = 4 + f dt^2 N (N + 1) / 2.
        let steps = simulation.state.step as f64;
        let x = simulation.state.bodies[0].rigid.position[0];
        let expected = 4.0 + 0.5 * force[0] * DT * DT * steps * (steps + 1.0);
        assert!((x - expected).abs() < 1e-9, "{coupling}: x = {x} after {steps} steps, expected {expected}");
    }
}

#[test]
fn gravity_on_a_free_sphere_is_the_momentum_the_box_gains() {
    let gravity = [0.0, 0.5, -1.0];
    for coupling in ["explicit", "implicit"] {
        for density_ratio in [1.5, 3.0] {
            let mut simulation = free_sphere(10.0, coupling, density_ratio, gravity, [0.0; 3]);
            let box_volume: f64 = simulation.config.domain.length.iter().product();
            for _ in 0..30 {
                simulation.step().expect("the run stays healthy");
                let body = &simulation.state.bodies[0];
                let excess = (density_ratio - 1.0) * body.points.volume;
                let mean = simulation.flow_diagnostics().mean_velocity;
                for axis in 0..3 {
                    let momentum = box_volume * mean[axis] + excess * body.rigid.velocity[axis];
                    let impulse = excess * gravity[axis] * simulation.state.time;
                    assert!(
                        (momentum - impulse).abs() < 1e-9 * (1.0 + impulse.abs()),
                        "{coupling}, rho_r {density_ratio}, axis {axis}, step {}: box momentum {momentum}, impulse of gravity {impulse}",
                        simulation.state.step
                    );
                }
            }
            let velocity = simulation.state.bodies[0].rigid.velocity;
            assert!(velocity[2] < 0.0 && velocity[1] > 0.0, "{coupling}: it falls along g: U = {velocity:?}");
        }
    }
}

/// The added-mass coefficient C_m that the acceleration of a sphere falling from rest implies,
/// a = (rho_r - 1) g / (rho_r + C_m), measured over steps 9-16 (after the first steps, in
/// which the explicit scheme's fluid has not yet felt the body).
fn added_mass(coupling: &str, density_ratio: f64) -> f64 {
    let gravity = 1.0;
    let mut simulation = free_sphere(1000.0, coupling, density_ratio, [0.0, 0.0, -gravity], [0.0; 3]);
    let mut speeds = Vec::new();
    for _ in 0..16 {
        simulation.step().expect("the run stays healthy");
        speeds.push(-simulation.state.bodies[0].rigid.velocity[2]);
    }
    let acceleration = (speeds[15] - speeds[8]) / (7.0 * DT);
    (density_ratio - 1.0) * gravity / acceleration - density_ratio
}

#[test]
fn a_falling_free_sphere_accelerates_with_one_added_mass_at_any_density() {
    // Re 1000 and t < 0.1: the viscous (Basset) force is a few percent of the added-mass force.
    // Measured (2026-12-15, a/dx 3, phi 0.028): C_m = 1.150 (rho_r 1.5) and 1.151 (rho_r 3),
    // explicit and implicit coupling alike; the potential-flow value is 0.5 x 1.09 for the
    // periodic images, the smoothed delta function makes the sphere look larger by about a cell.
    // The two densities must agree to 5% (mutations below).
    for coupling in ["explicit", "implicit"] {
        let (light, heavy) = (added_mass(coupling, 1.5), added_mass(coupling, 3.0));
        eprintln!("{coupling}: C_m = {light:.4} (rho_r 1.5), {heavy:.4} (rho_r 3)");
        assert!((light / heavy - 1.0).abs() < 0.05, "{coupling}: C_m = {light} at rho_r 1.5, {heavy} at rho_r 3");
        assert!((0.5..2.0).contains(&heavy), "{coupling}: C_m = {heavy}");
    }
}

#[test]
fn a_free_obstacle_in_a_monolayer_keeps_to_the_mid_plane_and_turns_about_z() {
    let config = common::load_case("runs/regression/monolayer_wedge.toml", &["time.steps=40"]);
    let mut simulation = Simulation::new(&config).expect("builds");
    let plane = 0.5 * config.domain.length[2];
    let wedge = simulation.state.bodies.len() - 1;
    let start = simulation.state.bodies[wedge].rigid.clone();
    for _ in 0..40 {
        simulation.step().expect("the run stays healthy");
        let rigid = &simulation.state.bodies[wedge].rigid;
        assert_eq!(rigid.position[2], plane, "the wedge left the plane at step {}", simulation.state.step);
        assert_eq!(rigid.velocity[2], 0.0, "U_z");
        assert_eq!(rigid.angular_velocity[0], 0.0, "omega_x");
        assert_eq!(rigid.angular_velocity[1], 0.0, "omega_y");
        let q = rigid.quaternion;
        assert!(q[1].abs() < 1e-12 && q[2].abs() < 1e-12, "the wedge tilted: quaternion {q:?}");
    }
    let end = simulation.state.bodies[wedge].rigid.clone();
    let moved = ((end.position[0] - start.position[0]).powi(2) + (end.position[1] - start.position[1]).powi(2)).sqrt();
    let turned = 2.0 * (end.quaternion[3] * start.quaternion[0] - end.quaternion[0] * start.quaternion[3]).abs();
    eprintln!("the wedge moved {moved:.3e} and turned {turned:.3e} rad");
    assert!(moved > 1e-4 && turned > 1e-4, "the wedge must move and turn (moved {moved}, turned {turned})");
}
