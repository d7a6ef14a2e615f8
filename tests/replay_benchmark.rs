//! Replay speed: every statistic of a synthetic 10^4-frame log of 200 squirmers and a wedge, with
//! a 64 x 64 field plane every 10 frames. Target: under a minute on 2 cores. Ignored by default;
//! run with
//! `cargo test --release --test replay_benchmark -- --ignored --nocapture`.
//! The statistics go to `$SQUIRM_BENCHMARK_OUT` when set (to look at the plots), else a
//! temporary folder that is removed afterwards.

use squirm::replay::{self, TimeWindow};
use std::time::Instant;

mod replay_support;
use replay_support::synthetic_input;

#[test]
#[ignore = "benchmark: run with --ignored --nocapture"]
fn replay_of_ten_thousand_frames_of_two_hundred_squirmers() {
    let built = Instant::now();
    let input = synthetic_input(10_000, 200, 10, 64, 42);
    println!("built the synthetic log in {:.1} s", built.elapsed().as_secs_f64());
    let keep = std::env::var_os("SQUIRM_BENCHMARK_OUT");
    let out = keep
        .clone()
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join(format!("squirm-replay-benchmark-{}", std::process::id())));
    let started = Instant::now();
    let mut last = Instant::now();
    let summary = replay::replay(&input, &out, &[], TimeWindow::default(), &mut |done, total| {
        println!("  {done}/{total} after {:.2} s", last.elapsed().as_secs_f64());
        last = Instant::now();
    })
    .unwrap();
    let elapsed = started.elapsed().as_secs_f64();
    println!(
        "replayed {} statistics of {} frames x {} squirmers and {} field planes in {elapsed:.1} s",
        summary.stats.len(),
        summary.frames.particles,
        summary.squirmers,
        summary.frames.fields
    );
    if keep.is_none() {
        let _ = std::fs::remove_dir_all(&out);
    }
    assert!(elapsed < 60.0, "replay took {elapsed:.1} s, the target is under a minute");
}
