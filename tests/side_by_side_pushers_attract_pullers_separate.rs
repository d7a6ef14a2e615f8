//! Pair interaction of two side-by-side squirmers (paper Fig. 2b, c; Ishikawa, Simmonds &
//! Pedley 2006; REFERENCES.md "Pairs"): centres 2.5 radii apart along y, both swimming along +z,
//! Re = 0.1. Pushers (beta = -3) first attract; pullers (beta = 3) at low Re are pushed apart at
//! once. Configuration: runs/validation/pair_side_by_side.toml (a/dx = 4).

mod common;

/// Centre-to-centre distance, (in the x-y plane normal to the swimming direction, in 3-D), after
/// each step.
fn separations(beta: f64, box_overrides: &[String], steps: u64) -> Vec<(f64, f64)> {
    let mut overrides = vec![format!("squirmers.beta={beta}")];
    overrides.extend(box_overrides.iter().cloned());
    let mut simulation = common::simulation("pair_side_by_side.toml", &overrides);
    let length = simulation.config.domain.length;
    let mut out = Vec::new();
    for _ in 0..steps {
        simulation.step().expect("the run stays healthy");
        let s = &simulation;
        let mut bodies = s.squirmers();
        let a = bodies.next().expect("two squirmers").rigid.position;
        let b = bodies.next().expect("two squirmers").rigid.position;
        let wrapped = |d: f64, l: f64| d - l * (d / l).round();
        let dx = wrapped(b[0] - a[0], length[0]);
        let dy = wrapped(b[1] - a[1], length[1]);
        let dz = wrapped(b[2] - a[2], length[2]);
        out.push((
            (dx * dx + dy * dy).sqrt(),
            (dx * dx + dy * dy + dz * dz).sqrt(),
        ));
    }
    out
}

fn lateral_separation(beta: f64, box_overrides: &[String], steps: u64) -> Vec<f64> {
    separations(beta, box_overrides, steps)
        .iter()
        .map(|s| s.0)
        .collect()
}

#[test]
fn side_by_side_pair_coarse() {
    // A smaller box (8 x 8 x 8, 32^3 cells, a/dx = 4) and the first 600 steps (t = 1.5): the
    // initial trend only. Measured: pushers 2.12, pullers 3.09 at t = 1.5. A sign error in B2 (pushers and pullers
    // swapped) or a missing hydrodynamic interaction (no change) fails.
    let small = vec![
        "domain.length=[8.0,8.0,8.0]".to_string(),
        "domain.cells=[32,32,32]".to_string(),
        "squirmers.list.0.position=[4.0,2.75,2.0]".to_string(),
        "squirmers.list.1.position=[4.0,5.25,2.0]".to_string(),
    ];
    let pusher_pair = separations(-3.0, &small, 600);
    let pushers: Vec<f64> = pusher_pair.iter().map(|s| s.0).collect();
    let pullers = lateral_separation(3.0, &small, 600);
    let (push_end, pull_end) = (*pushers.last().unwrap(), *pullers.last().unwrap());
    let closest = pusher_pair
        .iter()
        .map(|s| s.1)
        .fold(f64::INFINITY, f64::min);
    assert!(
        closest > 2.0 - 0.25,
        "pushers overlap by more than d_c: centre distance {closest}"
    );
    eprintln!("separation after t = 1.5 from 2.5: pushers {push_end:.4}, pullers {pull_end:.4}");
    assert!(push_end < 2.5 - 0.05, "pushers did not attract: {push_end}");
    assert!(
        pull_end > 2.5 + 0.05,
        "pullers did not separate: {pull_end}"
    );
}

#[test]
#[ignore = "about 5 minutes, and FAILS at present (the pushers pass through each other at t = 2): cargo test --release --test side_by_side_pushers_attract_pullers_separate -- --ignored --nocapture"]
fn side_by_side_pair_paper_box() {
    // The configuration's box (12 x 12 x 24) for t = 10 (4000 steps). Pushers approach to
    // contact (centre distance < 2 + 2 dx) and must never overlap by more than the collision
    // range d_c = 1 dx (issue 3); pullers separate at first. Measured: the pullers' lateral
    // separation grows 2.5 -> 3.0 (t = 1) -> 4.0 (t = 6) -> 3.7 (t = 10); the pushers close to
    // 2.19 at t = 1, then at t = 1.9-2.0 the collision force (up to 3e4) is cancelled by the
    // hydrodynamic force and the centres collapse to 0.08 apart: the squirmers overlap and
    // stay overlapped (docs/validation.md).
    let dx = 0.25;
    let pushers = separations(-3.0, &[], 4000);
    let pullers = lateral_separation(3.0, &[], 4000);
    let push_min = pushers.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    let pull_max = pullers.iter().cloned().fold(0.0, f64::max);
    let sample = |v: &[f64]| {
        (0..=10)
            .map(|i| v[(i * (v.len() - 1)) / 10])
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let push_distance: Vec<f64> = pushers.iter().map(|s| s.1).collect();
    eprintln!(
        "pushers' centre distance every t = 1: {}\npullers' lateral separation every t = 1: {}",
        sample(&push_distance),
        sample(&pullers)
    );
    assert!(
        push_min < 2.0 + 2.0 * dx,
        "pushers never came close: min distance {push_min}"
    );
    assert!(
        push_min > 2.0 - dx,
        "pushers overlap: centre distance {push_min} < 2 - d_c"
    );
    assert!(
        pullers[400] > 2.5 && pull_max > 3.0,
        "pullers did not separate: {pull_max}"
    );
}
