//! A squirmer swimming head-on into a wall, or into a fixed obstacle, is stopped inside the
//! collision range d_c and never penetrates (paper Eq. 4: f = kappa_0 M (1 - d/d_c) n with d the
//! surface gap, M = rho_r 4 pi a^3 / 3, d_c = `collision.range` cells). Through
//! `Simulation::step` with the fluid, a/dx 2, Re 0.1, a soft contact (kappa_0 = 200) so that the
//! squirmer is held well inside the range: the surface gap, computed here from the geometry,
//! stays positive at every step; once inside the range the squirmer stays there (held, not
//! bounced off), and the logged collision force at the end is Eq. (4) of that gap with the
//! configured stiffness, range and mass, normal to the wall or obstacle and pointing away.
//! Measured (2026-12-15, 2 s): held at gaps 0.70 (walls), 0.79 and 0.86 (sphere) of d_c = 1,
//! F_C within 0.1% of Eq. (4).
//!
//! Checked against hand mutations of src/collisions/mod.rs (each reverted): the bottom wall's
//! normal flipped (F_C.n = -781 against 781), the obstacle push flipped (penetrates at step
//! 418), the wall or the obstacle force doubled (300 against 150, 124 against 62), the wall gap
//! measured from half the radius (97 against 516): each fails.

use squirm::config::Config;
use squirm::geometry::{norm, sub};
use squirm::simulation::Simulation;

const STIFFNESS: f64 = 200.0;
const RANGE_CELLS: f64 = 2.0;

fn case(boundary_z: &str, obstacle: &str, position: [f64; 3], orientation: [f64; 3]) -> Simulation {
    let text = format!(
        r#"
[domain]
length = [8.0, 8.0, 8.0]
cells = [16, 16, 16]
boundary = ["periodic", "periodic", "{boundary_z}"]
[fluid]
re = 0.1
[time]
dt = 0.005
[collision]
stiffness = {STIFFNESS}
range = {RANGE_CELLS}
[forcing]
# a/dx 2 is below the implicit coupling's calibrated range (there a swimmer facing a wall 1.5
# radii away turns back); the contact force does not depend on the coupling.
coupling = "explicit"
[[squirmers.list]]
position = {position:?}
orientation = {orientation:?}
{obstacle}
"#
    );
    Simulation::new(&Config::from_toml_with_overrides(&text, &[]).expect("valid")).expect("builds")
}

/// Step `steps` times; `gap_and_normal` gives the surface gap of the squirmer and the outward
/// unit normal of what it swims into.
fn swim_into(simulation: &mut Simulation, steps: u64, gap_and_normal: impl Fn(&Simulation) -> (f64, [f64; 3])) {
    let dx = simulation.grid.spacing;
    let range = RANGE_CELLS * dx;
    let mass = simulation.state.bodies[0].mass();
    let mut closest = f64::INFINITY;
    let mut entered = None;
    for _ in 0..steps {
        simulation.step().expect("the run stays healthy");
        let (gap, _) = gap_and_normal(simulation);
        let step = simulation.state.step;
        assert!(gap > 0.0, "the squirmer penetrated: gap {gap} at step {step}");
        closest = closest.min(gap);
        if gap < range {
            entered.get_or_insert(step);
        } else if let Some(entered) = entered {
            panic!("the squirmer entered the range at step {entered} and left it again at step {step} (gap {gap})");
        }
    }
    let entered = entered.expect("the squirmer never reached the contact zone");
    assert!(entered < steps / 2, "the squirmer reached the range only at step {entered}");
    let (gap, normal) = gap_and_normal(simulation);
    let body = &simulation.state.bodies[0];
    let force = body.loads.force_collision;
    let expected = STIFFNESS * mass * (1.0 - gap / range);
    let along: f64 = (0..3).map(|a| force[a] * normal[a]).sum();
    let across = norm(sub(force, normal.map(|n| n * along)));
    eprintln!(
        "d_c {range}: entered at step {entered}, closest gap {closest:.4}, final gap {gap:.4}, F_C.n {along:.3} against Eq. 4 {expected:.3}"
    );
    assert!((along / expected - 1.0).abs() < 0.01, "F_C.n = {along}, Eq. (4) gives {expected} at gap {gap}");
    assert!(across < 1e-3 * along.abs(), "F_C has a component {across} along the surface");
}

#[test]
fn a_squirmer_swimming_into_a_wall_stops_inside_the_collision_range() {
    for (z, direction, wall) in [(2.5, -1.0, 0.0), (5.5, 1.0, 8.0)] {
        let mut simulation = case("wall", "", [4.0, 4.0, z], [0.0, 0.0, direction]);
        let radius = simulation.config.squirmers.radius;
        swim_into(&mut simulation, 600, |s| {
            let z = s.state.bodies[0].rigid.position[2];
            ((z - wall).abs() - radius, [0.0, 0.0, -direction])
        });
    }
}

#[test]
fn a_squirmer_swimming_into_a_fixed_obstacle_stops_inside_the_collision_range() {
    let sphere = "[[obstacles]]\nshape = \"sphere\"\ncenter = [4.0, 4.0, 4.0]\nradius = 1.0\nmotion = \"fixed\"";
    // Head-on along x, and along a diagonal of the x-y plane.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    for (start, direction) in [([0.6, 4.0, 4.0], [1.0, 0.0, 0.0]), ([1.6, 1.6, 4.0], [s, s, 0.0])] {
        let mut simulation = case("periodic", sphere, start, direction);
        let radius = simulation.config.squirmers.radius;
        swim_into(&mut simulation, 600, |s| {
            let arm = sub(s.state.bodies[0].rigid.position, [4.0, 4.0, 4.0]);
            let distance = norm(arm);
            (distance - 1.0 - radius, arm.map(|a| a / distance))
        });
    }
}
