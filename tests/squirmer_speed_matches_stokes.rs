//! Steady swimming speed of a single free squirmer against the free-space Stokes speed
//! U0 = 2 B1 / 3 (Blake 1971; REFERENCES.md), for a pusher, a neutral squirmer and a puller,
//! in a periodic box (configuration runs/validation/squirmer_speed.toml). A force-free swimmer
//! feels an O((a/L)^3) image correction, measured here as about 1.1 V/L^3 (7% in a box of 4
//! radii), which the checks remove. The speed is U.e averaged over the last 20% of
//! the steps; the explicit direct forcing approaches its steady state over thousands of steps
//! (docs/validation.md), so the runs are long in steps and the viscous number dt/(Re dx^2) is
//! kept at 0.4, where that approach is fastest per step. The forcing settings are the calibrated
//! ones of the configuration file (m = 2, retraction 0.32 dx, point spacing 1.2 dx), fitted at
//! a/dx = 8 for beta = 0: the a/dx = 8 check therefore shows that the calibration holds for the
//! pusher and the puller, not an independent accuracy for the neutral squirmer.

mod common;

/// Steady U/U0 and its change over the last window.
fn steady_speed(length: f64, cells: usize, reynolds: f64, beta: f64, steps: u64, extra: &[&str]) -> (f64, f64) {
    let dx = length / cells as f64;
    let dt = 0.4 * reynolds * dx * dx;
    let centre = 0.5 * length;
    let mut overrides = vec![
        format!("domain.length=[{length},{length},{length}]"),
        format!("domain.cells=[{cells},{cells},{cells}]"),
        format!("squirmers.list.0.position=[{centre},{centre},{centre}]"),
        format!("fluid.re={reynolds}"),
        format!("time.dt={dt}"),
        format!("squirmers.beta={beta}"),
    ];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    let mut simulation = common::simulation("squirmer_speed.toml", &overrides);
    let u0 = simulation.squirmer.stokes_speed();
    let speeds = common::record(&mut simulation, steps, common::swimming_speed);
    let steady = common::steady(&speeds, 0.2);
    eprintln!(
        "L {length} a/dx {} Re {reynolds} beta {beta:+} {extra:?}: U/U0 = {:.4} (change {:+.4} over the last window, {steps} steps)",
        cells as f64 / length,
        steady.mean / u0,
        steady.change / u0
    );
    (steady.mean / u0, steady.change / u0)
}

#[test]
fn squirmers_swim_forward_at_about_the_stokes_speed_coarse() {
    // Neutral squirmer at a/dx = 8 in a box of 4 radii, Re = 0.01, 2000 steps (t = 0.125),
    // box-corrected: measured 0.9146 in the box, 0.983 corrected (3000 steps: 0.918, 0.987). A 5% tolerance
    // catches a reversed slip, a missing factor 2/3, a halved active field, or the old forcing
    // defaults (spacing 1.0, m = 4: 1.18 in this box and rising).
    let (neutral, _) = steady_speed(4.0, 32, 0.01, 0.0, 2000, &[]);
    let neutral = common::unbounded(neutral, 4.0);
    assert!((neutral - 1.0).abs() < 0.05, "neutral: U/U0 = {neutral} (box-corrected)");
    // Pusher and puller at a/dx = 4, 1500 steps: only forward, at the right order of magnitude
    // (measured 0.928 and 0.844 box-corrected, with +-3% grid-locking fluctuations at this
    // resolution). In Stokes flow a lone squirmer's speed is 2 B1 / 3 whatever B2, so this check
    // does not see a B2 sign or factor-2 error (a flipped beta passes it); the stresslet flow that
    // B2 controls is tested in tests/squirmer_stresslet_matches_blake.rs.
    for beta in [-3.0, 3.0] {
        let (speed, _) = steady_speed(4.0, 16, 0.01, beta, 1500, &[]);
        let speed = common::unbounded(speed, 4.0);
        assert!((speed - 1.0).abs() < 0.25, "beta {beta}: U/U0 = {speed} (box-corrected)");
    }
}

#[test]
#[ignore = "about 6 minutes: cargo test --release --test squirmer_speed_matches_stokes -- --ignored --nocapture"]
fn squirmer_speed_within_three_percent_at_paper_resolution() {
    // a/dx = 8 (the paper's resolution), Re = 0.01, boxes of 4 and 8 radii (3000 and 2500
    // steps), extrapolated to an infinite box with U(L) = U_inf (1 - C V/L^3) fitted from the
    // two boxes. Measured U_inf/U0 = 0.998 / 0.988 / 0.982 (beta -3 / 0 / 3), C = 1.12 / 1.09 /
    // 1.04, last-window changes < 0.8%. Issue 3 asks for "within a few percent"; we require 3%,
    // steadiness within 1% per window, and an image coefficient C between 0.5 and 2.
    // With the current defaults (m = 4, retraction 0.3, spacing 1.0) the box of 4 alone reads
    // 1.17-1.19 and still rising: the test fails.
    for beta in [0.0, -3.0, 3.0] {
        let (small, change_small) = steady_speed(4.0, 32, 0.01, beta, 3000, &[]);
        let (large, change_large) = steady_speed(8.0, 64, 0.01, beta, 2500, &["output.log_every=25"]);
        let fraction = |l: f64| 4.0 / 3.0 * std::f64::consts::PI / l.powi(3);
        let coefficient = (large - small) / (large * fraction(4.0) - small * fraction(8.0));
        let speed = large / (1.0 - coefficient * fraction(8.0));
        eprintln!("beta {beta:+}: U_inf/U0 = {speed:.4}, image coefficient {coefficient:.3}");
        assert!(change_small.abs() < 0.01 && change_large.abs() < 0.01, "beta {beta}: still changing");
        assert!((0.5..2.0).contains(&coefficient), "beta {beta}: image coefficient {coefficient}");
        assert!((speed - 1.0).abs() < 0.03, "beta {beta}: U_inf/U0 = {speed}");
    }
}
