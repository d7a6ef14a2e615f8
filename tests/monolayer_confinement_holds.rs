//! `squirmers.confine = "monolayer"` (paper Sec. III A: squirmers move in the plane z = Lz/2 and
//! turn about z only) holds through the coupled step with collisions, walls and a free wedge
//! (runs/regression/monolayer_wedge.toml, 40 steps): every squirmer's centre stays at
//! z = Lz/2 exactly, its velocity has no z component, its angular velocity no x or y component,
//! its orientation stays in the plane; and the squirmers do move (so the check is not of a
//! frozen state).
//!
//! Checked against hand mutations (each reverted):
//! - the `Mobility::InPlane` clamps of U_z removed in both places (src/particles/forcing.rs after
//!   Eq. 25 and src/collisions/mod.rs in the sub-step): squirmer 0 leaves the plane at step 1
//!   (z = 1.4999965), fails. Removing only the forcing clamp passes: the collision sub-step
//!   clamps U_z again before any body moves, so either clamp alone keeps the plane;
//! - the in-plane angular response made 3-D (`Mobility::InPlane` answered like `Free` in
//!   `Body::angular_response`, src/particles/mod.rs): omega_x = -1.4e-3, fails.

mod common;

#[test]
fn monolayer_squirmers_stay_in_the_mid_plane_and_turn_about_z() {
    let config = common::load_case("runs/regression/monolayer_wedge.toml", &["time.steps=40"]);
    let mut simulation = squirm::simulation::Simulation::new(&config).expect("builds");
    let plane = 0.5 * config.domain.length[2];
    let start: Vec<[f64; 3]> = simulation.squirmers().map(|b| b.rigid.position).collect();
    for _ in 0..40 {
        simulation.step().expect("the run stays healthy");
        for (index, body) in simulation.squirmers().enumerate() {
            let rigid = &body.rigid;
            assert_eq!(rigid.position[2], plane, "squirmer {index} left the plane at step {}", simulation.state.step);
            assert_eq!(rigid.velocity[2], 0.0, "squirmer {index}: U_z");
            assert_eq!(rigid.angular_velocity[0], 0.0, "squirmer {index}: omega_x");
            assert_eq!(rigid.angular_velocity[1], 0.0, "squirmer {index}: omega_y");
            assert!(body.orientation()[2].abs() < 1e-12, "squirmer {index}: e_z = {}", body.orientation()[2]);
        }
    }
    let moved = simulation
        .squirmers()
        .zip(&start)
        .map(|(b, s)| ((b.rigid.position[0] - s[0]).powi(2) + (b.rigid.position[1] - s[1]).powi(2)).sqrt())
        .fold(0.0, f64::max);
    assert!(moved > 0.01, "the squirmers must move (largest in-plane displacement {moved})");
}
