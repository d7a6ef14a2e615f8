//! Drag on a fixed sphere in a periodic simple-cubic array (REFERENCES.md: Zick & Homsy 1982,
//! Sangani & Acrivos 1982). A uniform body force f drives the flow through the array; at steady
//! state F = f L^3 and K = F / (6 pi mu a U) with mu = 1/Re (the dimensionless viscosity) and U
//! the superficial velocity, the box average of u (/diagnostics mean_velocity; the fictitious
//! fluid inside the fixed sphere is held at rest, so it counts as solid). Configuration:
//! runs/validation/sphere_array_drag.toml. Reference K from the Sangani & Acrivos series at
//! chi = 2a/L.

mod common;

/// K measured after `steps`, its change over the last 20% of the steps, and the reference.
fn drag_coefficient(length: f64, cells: usize, dt: f64, steps: u64) -> (f64, f64, f64, f64) {
    let centre = 0.5 * length;
    let overrides = vec![
        format!("domain.length=[{length},{length},{length}]"),
        format!("domain.cells=[{cells},{cells},{cells}]"),
        format!("obstacles.0.center=[{centre},{centre},{centre}]"),
        format!("time.dt={dt}"),
    ];
    let mut simulation = common::simulation("sphere_array_drag.toml", &overrides);
    let reynolds = simulation.config.fluid.re;
    let force_density = simulation.config.fluid.body_force[0];
    let force = force_density * length.powi(3);
    let velocities = common::record(&mut simulation, steps, |s| s.flow_diagnostics().mean_velocity[0]);
    let steady = common::steady(&velocities, 0.2);
    let k = force * reynolds / (6.0 * std::f64::consts::PI * steady.mean);
    let k_before = force * reynolds / (6.0 * std::f64::consts::PI * (steady.mean - steady.change));
    // The fluid force on the held sphere balances f L^3 at steady state (momentum balance of the box).
    let held = simulation.state.bodies[0].loads.force_hydro[0];
    let reference = common::sangani_acrivos(2.0 / length);
    eprintln!(
        "L {length} (phi {:.4}) a/dx {}: K = {k:.4} (change {:+.2e} over the last window), reference {reference:.4}, error {:+.2}%, held force / f L^3 = {:.4}",
        4.0 / 3.0 * std::f64::consts::PI / length.powi(3),
        cells as f64 / length,
        k - k_before,
        100.0 * (k / reference - 1.0),
        held / force
    );
    (k, k - k_before, reference, held / force)
}

#[test]
fn sphere_array_drag_coarse() {
    // a/dx = 4, phi = 0.065 (L = 4), 1500 steps (t = 3; the start-up time of the flow through
    // the array is L^3 Re / (6 pi K) = 0.12): a cheap run that would catch a wrong viscosity, a
    // missing factor of the force or of the volume (errors of 2x), or a sphere that lets fluid
    // through. Measured K = 2.925 against 2.842 (+2.9%; the smoothed delta function makes the
    // sphere look larger), changing by 0.05% over the last window (the implicit coupling: 2.791,
    // -1.8%; its retraction was calibrated at a/dx 5 and 8). Tolerance 10%, steady to 1%.
    let (k, change, reference, held) = drag_coefficient(4.0, 16, 0.002, 1500);
    assert!(change.abs() < 0.01 * k, "not steady: K changed by {change}");
    assert!((k / reference - 1.0).abs() < 0.10, "K = {k}, reference {reference}");
    assert!((held - 1.0).abs() < 0.02, "held force / f L^3 = {held}");
}

#[test]
#[ignore = "about 1 minute: cargo test --release --test sphere_array_drag_matches_zick_homsy -- --ignored"]
fn sphere_array_drag_converges_with_resolution() {
    // Two volume fractions (L = 4: phi = 0.065; L = 3: phi = 0.155; cells must be even) at a/dx = 4 and 8.
    // The error must fall with a/dx and be within 5% at a/dx = 8 (REFERENCES.md: about 5%
    // expected at the paper's resolution). Measured: phi = 0.065: +2.9% -> +1.9%; phi = 0.155:
    // +4.5% -> +2.7% (a/dx 4 -> 8).
    for length in [4.0, 3.0] {
        let (k4, _, reference, _) = drag_coefficient(length, (4.0 * length) as usize, 0.002, 1500);
        let (k8, change, _, held) = drag_coefficient(length, (8.0 * length) as usize, 0.0005, 3000);
        let (e4, e8) = ((k4 / reference - 1.0).abs(), (k8 / reference - 1.0).abs());
        assert!(change.abs() < 0.01 * k8, "not steady: K changed by {change}");
        assert!(e8 < e4, "error does not fall with resolution: {e4} -> {e8}");
        assert!(e8 < 0.05, "K = {k8} at a/dx = 8, reference {reference}");
        assert!((held - 1.0).abs() < 0.02, "held force / f L^3 = {held}");
    }
}
