//! The soft-sphere collision model of Eq. (4), without the fluid: pairwise forces are equal and
//! opposite (they sum to zero over all pairs), head-on spheres at the swimming speed never
//! overlap at the paper's stiffness (energy balance: the closest gap is
//! d_c - sqrt(2 d_c U^2 / kappa_0) = 0.468 for d_c = 2 cells = 0.5, U = 1, kappa_0 = 1000: a
//! penetration of 0.0316, matched to 10%), and the cell list finds exactly the contacts a
//! brute-force pair loop finds, for 10^4 particles. The same contact through `Simulation`, with
//! the stiffness x mass wiring of the real run, is tests/collision_stiffness_through_simulation.rs.

#![allow(clippy::needless_range_loop)]

use squirm::collisions::{CollisionModel, collision_loads};
use squirm::config::Config;
use squirm::geometry::PeriodicBox;
use squirm::geometry::{norm, sub};
use squirm::particles::Body;
use squirm::particles::placement::initial_bodies;
use squirm::rigid_motion::collision_substeps;

fn model(config: &Config, shapes: Vec<squirm::geometry::BodyShape>) -> CollisionModel {
    let radius = config.squirmers.radius;
    let mass = config.squirmers.density_ratio * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    CollisionModel {
        squirmer_radius: radius,
        force_at_contact: config.collision.stiffness * mass,
        range: config.collision.range * config.dx(),
        substeps: config.time.collision_substeps,
        periodic_box: PeriodicBox { length: config.domain.length, periodic: [true, true, true] },
        walls_z: None,
        obstacle_shapes: shapes,
    }
}

fn config(text: &str) -> Config {
    Config::from_toml_with_overrides(text, &[]).unwrap()
}

const PAIR: &str = r#"
[domain]
length = [16.0, 8.0, 8.0]
cells = [64, 32, 32]
boundary = ["periodic", "periodic", "periodic"]
[time]
dt = 0.002
collision_substeps = 10
[[squirmers.list]]
position = [5.0, 4.0, 4.0]
orientation = [1.0, 0.0, 0.0]
[[squirmers.list]]
position = [8.0, 4.0, 4.0]
orientation = [-1.0, 0.0, 0.0]
"#;

#[test]
fn head_on_spheres_do_not_overlap_and_forces_balance() {
    let config = config(PAIR);
    let initial = initial_bodies(&config).unwrap();
    let model = model(&config, initial.obstacle_shapes);
    let mut bodies: Vec<Body> = initial.bodies;
    bodies[0].rigid.velocity = [1.0, 0.0, 0.0];
    bodies[1].rigid.velocity = [-1.0, 0.0, 0.0];
    let mut closest = f64::INFINITY;
    let mut touched = false;
    for _ in 0..2000 {
        let (loads, contacts) = collision_loads(&model, &bodies);
        let total: Vec<f64> = (0..3).map(|a| loads[0].0[a] + loads[1].0[a]).collect();
        assert!(total.iter().all(|f| f.abs() <= 1e-9 * model.force_at_contact), "forces do not balance: {total:?}");
        touched |= contacts > 0;
        collision_substeps(&model, &mut bodies, config.time.dt);
        let gap = norm(sub(bodies[0].rigid.position, bodies[1].rigid.position)) - 2.0;
        closest = closest.min(gap);
    }
    let predicted = model.range - (2.0 * model.range / config.collision.stiffness).sqrt();
    assert!(touched, "the spheres must reach the contact zone");
    assert!(closest > 0.0, "overlap {closest}");
    // Discrete sub-steps follow the energy balance closely: the penetration within 10% (a factor
    // 2 in the stiffness changes it by sqrt 2).
    let (penetration, expected) = (model.range - closest, model.range - predicted);
    eprintln!("penetration {penetration}, energy balance {expected}");
    assert!((penetration / expected - 1.0).abs() < 0.1, "closest gap {closest}, energy balance {predicted}");
    // They part again: elastic repulsion.
    assert!(bodies[0].rigid.velocity[0] < 0.0 && bodies[1].rigid.velocity[0] > 0.0);
}

#[test]
fn cell_list_matches_brute_force_for_ten_thousand_particles() {
    let config = config(
        r#"
[domain]
length = [400.0, 400.0, 8.0]
cells = [800, 800, 16]
boundary = ["periodic", "periodic", "periodic"]
[squirmers]
confine = "monolayer"
[squirmers.random]
count = 10000
seed = 3
min_gap = 0.0
[collision]
range = 2.0
"#,
    );
    let initial = initial_bodies(&config).unwrap();
    let model = model(&config, initial.obstacle_shapes);
    let mut bodies = initial.bodies;
    // Squeeze positions towards the centre line so that many pairs are in contact.
    for body in &mut bodies {
        body.rigid.position[0] = 200.0 + 0.98 * (body.rigid.position[0] - 200.0);
    }
    let (loads, contacts) = collision_loads(&model, &bodies);
    let mut brute = vec![[0.0; 3]; bodies.len()];
    let mut brute_contacts = 0;
    for i in 0..bodies.len() {
        for j in 0..bodies.len() {
            if i == j {
                continue;
            }
            let separation = model.periodic_box.separation(bodies[j].rigid.position, bodies[i].rigid.position);
            let distance = norm(separation);
            let gap = distance - 2.0;
            if gap < model.range {
                let magnitude = model.force_at_contact * (1.0 - gap / model.range);
                for a in 0..3 {
                    brute[i][a] += separation[a] * magnitude / distance;
                }
                brute_contacts += usize::from(j > i);
            }
        }
    }
    assert!(brute_contacts > 100, "the test needs contacts ({brute_contacts})");
    assert_eq!(contacts as usize, brute_contacts);
    for (i, force) in brute.iter().enumerate() {
        for a in 0..3 {
            // Same terms, possibly summed in another order: equal to round-off.
            assert!((loads[i].0[a] - force[a]).abs() <= 1e-9 * model.force_at_contact, "particle {i}");
        }
    }
}
