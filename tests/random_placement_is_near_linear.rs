//! Seeded random placement checks each candidate against the squirmers of the neighbouring cells
//! of a cell list, not against every squirmer placed so far (issue 11: a million attempts
//! against tens of thousands of squirmers took minutes). A large feasible placement finishes in
//! well under a second, placing 4x as many squirmers costs about 4x (not 16x), and the result
//! is exactly what the definition says: every pair at least 2a + gap apart (checked here
//! brute force, nearest image), every squirmer in the mid-plane.
//!
//! Measured (2026-12-15, release, 2 shared cores): 12 500 / 50 000 squirmers at 30% of the
//! plane in 0.064 / 0.20 s with the cell list; the former all-pairs check took 2.8 / 39.6 s
//! (this test fails on it).

use std::time::{Duration, Instant};

use squirm::config::Config;
use squirm::particles::placement::initial_bodies;

/// `count` squirmers on 30% of a monolayer's plane (a = 1, dx = 0.5, min_gap 0.5 cells).
fn monolayer(count: usize) -> Config {
    let side = (count as f64 * std::f64::consts::PI / 0.3).sqrt();
    let cells = 2 * (side as usize + 1);
    let side = cells as f64 / 2.0;
    let text = format!(
        r#"
[domain]
length = [{side}, {side}, 4.0]
cells = [{cells}, {cells}, 8]
boundary = ["periodic", "periodic", "wall"]
[squirmers]
confine = "monolayer"
[squirmers.random]
count = {count}
seed = 3
min_gap = 0.5
"#
    );
    Config::from_toml_with_overrides(&text, &[]).expect("valid")
}

fn place(count: usize) -> Duration {
    let config = monolayer(count);
    let started = Instant::now();
    let bodies = initial_bodies(&config).expect("feasible").bodies;
    let elapsed = started.elapsed();
    assert_eq!(bodies.len(), count);
    eprintln!("{count} squirmers placed in {elapsed:?}");
    elapsed
}

#[test]
fn a_large_feasible_random_placement_finishes_fast() {
    let small = place(12_500);
    let large = place(50_000);
    assert!(large < Duration::from_secs(3), "50 000 squirmers took {large:?}");
    assert!(large < 10 * small.max(Duration::from_millis(5)), "4x the squirmers took {large:?} against {small:?}");
}

#[test]
fn placed_squirmers_keep_the_gap_from_every_other() {
    let config = monolayer(2_000);
    let bodies = initial_bodies(&config).expect("feasible").bodies;
    let periodic_box = config.domain.periodic_box();
    let least = 2.0 * config.squirmers.radius + 0.5 * config.dx();
    let positions: Vec<[f64; 3]> = bodies.iter().map(|b| b.rigid.position).collect();
    for (i, a) in positions.iter().enumerate() {
        assert_eq!(a[2], 2.0, "squirmer {i} is not in the mid-plane");
        for (j, b) in positions.iter().enumerate().skip(i + 1) {
            let distance = periodic_box.distance_squared(*a, *b, false).sqrt();
            assert!(distance >= least, "squirmers {i} and {j} are {distance} apart, less than {least}");
        }
    }
}
