//! Paper Fig. 2 (after Ishikawa, Simmonds & Pedley 2006): two squirmers side by side, swimming
//! along z with a surface gap of one radius. Pushers (beta = -3) attract and touch; pullers
//! (beta = +3) at low Re are pushed apart at once. Case: runs/validation/pair_side_by_side.toml.

mod common;

use common::load_case;
use squirm::simulation::Simulation;

const CASE: &str = "runs/validation/pair_side_by_side.toml";

/// Surface gap of the pair (nearest image) after `steps`, and its smallest value on the way.
fn gaps(overrides: &[&str], steps: u64) -> (f64, f64) {
    let config = load_case(CASE, overrides);
    let length = config.domain.length;
    let mut simulation = Simulation::new(&config).unwrap();
    let gap = |simulation: &Simulation| {
        let (a, b) = (&simulation.state.bodies[0].rigid.position, &simulation.state.bodies[1].rigid.position);
        let d: Vec<f64> = (0..3).map(|i| a[i] - b[i] - length[i] * ((a[i] - b[i]) / length[i]).round()).collect();
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - 2.0
    };
    let mut smallest = f64::INFINITY;
    for _ in 0..steps {
        simulation.step().unwrap();
        smallest = smallest.min(gap(&simulation));
    }
    (gap(&simulation), smallest)
}

#[test]
fn pushers_attract_and_pullers_separate_at_coarse_resolution() {
    // a/dx = 2.7, t = 1: crude, but the sign of the interaction is robust (measured with the
    // earlier retraction 0.25: pushers 1.0 -> 0.56, pullers 1.0 -> 1.38). The bounds leave room for the coarse grid while a sign
    // error (pushers separating, pullers closing) fails both.
    let coarse = ["domain.cells=[32,32,32]", "collision.range=1.5"];
    let (pushers, _) = gaps(&[&coarse[..], &["squirmers.beta=-3.0"]].concat(), 200);
    let (pullers, _) = gaps(&[&coarse[..], &["squirmers.beta=3.0"]].concat(), 200);
    assert!(pushers < 0.8, "pushers must approach: gap {pushers}");
    assert!(pullers > 1.2, "pullers must separate: gap {pullers}");
}

#[test]
fn pushers_attract_and_pullers_separate_in_the_implicit_coupling() {
    // a/dx = 5, viscous number 1.25, t = 1 (200 steps): measured (2026-12-15) pushers 0.99 ->
    // 0.448, pullers 1.01 -> 1.391; run on to t = 10 the pushers glide in contact at the
    // collision range (0.384, never closer) and the pullers part to 2.47 (docs/validation.md).
    let implicit = ["forcing.coupling=\"implicit\"", "domain.cells=[60,60,60]"];
    let (pushers, closest) = gaps(&[&implicit[..], &["squirmers.beta=-3.0"]].concat(), 200);
    let (pullers, _) = gaps(&[&implicit[..], &["squirmers.beta=3.0"]].concat(), 200);
    assert!(pushers < 0.6 && closest > 0.3, "pushers must approach, not overlap: gap {pushers}, closest {closest}");
    assert!(pullers > 1.25, "pullers must separate: gap {pullers}");
}

#[test]
#[ignore = "long: about 5 minutes on 2 cores; cargo test --release --test pair_interaction_matches_fig2 -- --ignored"]
fn pushers_touch_glide_and_part_pullers_separate() {
    // a/dx = 4, Re = 0.1, t = 10. Measured: pushers close to the collision range (smallest gap
    // 0.47 against d_c = 0.5), glide in contact to t = 8, then turn and part (gap 1.01 at t = 10);
    // pullers separate to a gap of 1.96 by t = 5.
    let (pushers_end, pushers_closest) = gaps(&["squirmers.beta=-3.0"], 2000);
    let (pullers_end, pullers_closest) = gaps(&["squirmers.beta=3.0"], 2000);
    assert!(pushers_closest < 0.55, "pushers must touch: closest {pushers_closest}");
    assert!(pushers_end > pushers_closest + 0.1, "pushers must part again: end {pushers_end}");
    assert!(pullers_closest > 0.95, "pullers never approach: closest {pullers_closest}");
    assert!(pullers_end > 1.5, "pullers separate: end {pullers_end}");
}
