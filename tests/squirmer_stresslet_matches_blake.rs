//! What B2 controls: the stresslet flow around a pusher and a puller against Blake's (1971)
//! squirmer field (REFERENCES.md). In the lab frame, for the two modes B1, B2 (u_theta^s = B1 sin
//! + B2 sin cos, swimming along e),
//!
//!   u_r = (2/3) B1 (a/r)^3 cos(theta) + B2 [(a/r)^4 - (a/r)^2] P2(cos theta).
//!
//! On the swimming axis at r = 2a ahead (theta = 0) and behind (theta = pi) of the centre, the
//! velocity along e is u_front = g B1 + f B2 and u_back = g B1 - f B2 (f = (a/r)^4 - (a/r)^2 =
//! -3/16, g = (2/3)(a/r)^3), so D = u_front - u_back = 2 f B2 = -3 B2 / 8 is the stresslet part
//! alone: +1.6875 for the pusher (beta = -3, fluid pushed out ahead and behind), -1.6875 for the
//! puller (beta = 3). Taking the difference removes the uniform back-flow of the periodic box; the
//! box's other image terms are a few percent at r = 2a in a box of 8 radii.
//!
//! Setup: runs/validation/squirmer_speed.toml, box 8, Re = 0.01, D sampled every 20 steps with
//! the trilinear delta in the frame of the moving body, in two cases:
//! - the paper's explicit scheme at a/dx = 4, viscous number 0.4, D averaged over steps 400-800
//!   (t = 0.1-0.2): measured (2026-12-15) D/D_Blake = 1.028 (pusher), 1.025 (puller);
//! - the implicit coupling at a/dx = 5 and the paper's viscous number 5 (dt = 0.002), steps
//!   100-260 (t = 0.2-0.52): 0.996, 0.997. Its B2 stretch was calibrated on this flow
//!   (`particles::Discretization::active_stretch`); with the B1 mode's stretch for both modes it
//!   read 1.43, which this test fails.
//!
//! About 30 s for the four runs. The tolerance is 10%.
//!
//! Checked against hand mutations (each reverted):
//! - `b2: 2.0 * squirmers.beta * squirmers.b1` in src/simulation/mod.rs (B2 doubled): D/D_Blake
//!   = 2.05 (pusher), fails;
//! - `b2: -squirmers.beta * squirmers.b1` (B2 sign flipped): D/D_Blake = -1.03, fails;
//! - the B2 term of the radial active velocity in src/particles/squirmer.rs doubled
//!   (`2.0 * self.b2 * (3 cos^2 - 1)`): D/D_Blake = 1.13 and 1.15, fails.
//!
//! (The free swimming speed of one squirmer does not depend on B2 in Stokes flow, which is why
//! tests/squirmer_speed_matches_stokes.rs cannot see these errors.)

mod common;

use squirm::geometry::{add, dot, scale};
use squirm::particles::delta::{self, Kernel};

const RADIUS_OF_PROBE: f64 = 2.0;

/// One case: the coupling, the cells across the box of 8 radii, the viscous number dt/(Re dx^2)
/// and the steps over which D is averaged.
struct Case {
    coupling: &'static str,
    cells: usize,
    viscous_number: f64,
    steps: std::ops::RangeInclusive<u64>,
}

/// D / D_Blake averaged over `case.steps`.
fn stresslet_ratio(case: &Case, beta: f64) -> f64 {
    let (length, cells, reynolds) = (8.0, case.cells, 0.01);
    let dx = length / cells as f64;
    let dt = case.viscous_number * reynolds * dx * dx;
    let centre = 0.5 * length;
    let overrides = vec![
        format!("domain.length=[{length},{length},{length}]"),
        format!("domain.cells=[{cells},{cells},{cells}]"),
        format!("squirmers.list.0.position=[{centre},{centre},{centre}]"),
        format!("fluid.re={reynolds}"),
        format!("time.dt={dt}"),
        format!("squirmers.beta={beta}"),
        format!("forcing.coupling=\"{}\"", case.coupling),
    ];
    let mut simulation = common::simulation("squirmer_speed.toml", &overrides);
    let radius = simulation.config.squirmers.radius;
    // Blake's B2 from the configuration, independent of the code's own SquirmerModel.
    let b2 = beta * simulation.config.squirmers.b1;
    let q = radius / (RADIUS_OF_PROBE * radius);
    let blake = 2.0 * (q.powi(4) - q.powi(2)) * b2;
    let mut samples = Vec::new();
    while simulation.state.step < *case.steps.end() {
        simulation.step().expect("the run stays healthy");
        if case.steps.contains(&simulation.state.step) && simulation.state.step.is_multiple_of(20) {
            let body = simulation.squirmers().next().expect("one squirmer");
            let (x, e) = (body.rigid.position, body.orientation());
            let along = |offset: f64| {
                let point = add(x, scale(e, offset * radius));
                dot(delta::interpolate(&simulation.grid, Kernel::Trilinear, &simulation.state.fluid.velocity, point), e)
            };
            samples.push(along(RADIUS_OF_PROBE) - along(-RADIUS_OF_PROBE));
        }
    }
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    eprintln!(
        "{} a/dx {}: beta {beta:+}: D = {mean:.4}, Blake {blake:.4}, ratio {:.3}",
        case.coupling,
        cells / 8,
        mean / blake
    );
    mean / blake
}

#[test]
fn pusher_and_puller_stresslet_flows_match_blake() {
    let cases = [
        Case { coupling: "explicit", cells: 32, viscous_number: 0.4, steps: 400..=800 },
        Case { coupling: "implicit", cells: 40, viscous_number: 5.0, steps: 100..=260 },
    ];
    for case in &cases {
        for beta in [-3.0, 3.0] {
            let ratio = stresslet_ratio(case, beta);
            assert!((ratio - 1.0).abs() < 0.10, "{}, beta {beta}: D / D_Blake = {ratio}", case.coupling);
        }
    }
}
