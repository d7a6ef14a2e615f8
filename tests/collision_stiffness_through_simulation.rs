//! The soft-sphere contact of Eq. (4) as the simulation wires it (stiffness kappa_0 times the
//! squirmer mass M = rho_r 4 pi a^3 / 3, range d_c = `collision.range` cells, the sub-steps),
//! checked through `Simulation::step` with the fluid: two heavy passive spheres (B1 = 0,
//! density ratio 10, Re 10, a/dx 4) meet head-on. Entering the contact zone at speed V each
//! (reduced mass M/2, relative speed 2V), they stop where the spring energy kappa_0 M delta^2 /
//! (2 d_c) equals the kinetic energy M V^2: the penetration into the range is
//! delta = sqrt(2 d_c V^2 / kappa_0) (energy balance of Eq. 4's linear spring). V is measured
//! when the gap first drops below d_c, so the fluid's slowing of the approach does not enter; the
//! fluid's added mass during the short contact raises delta by ~ sqrt(1 + 0.5/rho_r) = 2.5%.
//!
//! Measured (2026-12-15): V = 1.563, delta = 0.0523 against 0.0494 (+5.8%); 1 s. Tolerance 12%:
//! a factor 2 in the stiffness changes delta by a factor sqrt(2) (-29% / +41%).
//!
//! Checked against hand mutations of src/simulation/mod.rs (each reverted):
//! - `force_at_contact: 2.0 * config.collision.stiffness * squirmer_mass`: delta/predicted =
//!   0.75, fails;
//! - `force_at_contact: 0.5 * ...`: 1.49, fails;
//! - the force without the density ratio (`stiffness * squirmer_mass / density_ratio`): 3.31,
//!   fails;
//! - `range: config.collision.range` (cells read as lengths, d_c = 2 instead of 0.5): the
//!   spheres start inside the range and the step fails, the test fails.

use squirm::config::Config;
use squirm::geometry::{norm, sub};
use squirm::simulation::Simulation;

const PAIR: &str = r#"
[domain]
length = [12.0, 6.0, 6.0]
cells = [48, 24, 24]
boundary = ["periodic", "periodic", "periodic"]
[fluid]
re = 10.0
[time]
dt = 0.002
collision_substeps = 10
[squirmers]
b1 = 0.0
density_ratio = 10.0
[[squirmers.list]]
position = [4.5, 3.0, 3.0]
orientation = [1.0, 0.0, 0.0]
[[squirmers.list]]
position = [7.2, 3.0, 3.0]
orientation = [-1.0, 0.0, 0.0]
"#;

#[test]
fn head_on_penetration_matches_the_configured_stiffness() {
    let config = Config::from_toml_with_overrides(PAIR, &[]).expect("valid configuration");
    let mut simulation = Simulation::new(&config).expect("builds");
    simulation.state.bodies[0].rigid.velocity = [2.0, 0.0, 0.0];
    simulation.state.bodies[1].rigid.velocity = [-2.0, 0.0, 0.0];
    // The outside values: the configured range in cells times dx, the configured stiffness.
    let range = config.collision.range * config.domain.length[0] / config.domain.cells[0] as f64;
    let mut closest = f64::INFINITY;
    let mut entry_speed = None;
    for _ in 0..150 {
        simulation.step().expect("the run stays healthy");
        let bodies = &simulation.state.bodies;
        let gap = norm(sub(bodies[0].rigid.position, bodies[1].rigid.position)) - 2.0 * config.squirmers.radius;
        if gap < range && entry_speed.is_none() {
            entry_speed = Some(0.5 * (bodies[0].rigid.velocity[0] - bodies[1].rigid.velocity[0]));
        }
        closest = closest.min(gap);
    }
    let speed = entry_speed.expect("the spheres reach the contact zone");
    let penetration = range - closest;
    let predicted = (2.0 * range * speed * speed / config.collision.stiffness).sqrt();
    eprintln!("d_c {range}, entry speed {speed:.4}, penetration {penetration:.5}, energy balance {predicted:.5}");
    assert!(closest > 0.0, "the spheres overlap: gap {closest}");
    assert!(
        (penetration / predicted - 1.0).abs() < 0.12,
        "penetration {penetration} against the energy balance {predicted} (ratio {})",
        penetration / predicted
    );
    // They part again.
    let bodies = &simulation.state.bodies;
    assert!(bodies[0].rigid.velocity[0] < 0.0 && bodies[1].rigid.velocity[0] > 0.0, "the spheres must rebound");
}
