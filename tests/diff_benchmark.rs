//! `squirm diff` speed: two run folders, each a 10^4-frame log of 200 squirmers and a wedge
//! (diagnostics every frame, a 64 x 64 field plane every 10th) and a 128^3 checkpoint with 201
//! bodies; B's squirmer velocities differ from frame 5000 on and its u field everywhere, so
//! both the bitwise fast path and the difference path are timed. Target: well under a minute
//! on 2 cores. Ignored by default; run with
//! `cargo test --release --test diff_benchmark -- --ignored --nocapture`.
//! With `SQUIRM_BENCHMARK_KEEP` set, the two folders (under the target's temporary folder) are
//! kept, and reused by the next run instead of being written again.

mod log_support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use log_support::{Random, diagnostics, obstacles, particles};
use squirm::geometry::BodyShape;
use squirm::log::{ChannelLayout, ChannelSequences, SegmentWriter, segment_path};
use squirm::simulation::records::FieldPlaneRecord;

const FRAMES: u64 = 10_000;
const SQUIRMERS: u32 = 200;
const CELLS: u64 = 128;
const POINTS_PER_BODY: u64 = 500;

fn plane(step: u64, random: &mut Random) -> FieldPlaneRecord {
    let mut array = || (0..64 * 64).map(|_| random.unit()).collect::<Vec<_>>();
    FieldPlaneRecord {
        step,
        time: step as f64 * 0.002,
        name: "mid_z".into(),
        normal: squirm::geometry::Axis::Z,
        coordinate: 16.0,
        size: [64, 64],
        origin: [0.25, 0.25, 16.0],
        spacing: 0.5,
        u: array(),
        v: array(),
        w: array(),
        p: array(),
        solid: array(),
    }
}

/// Write a run folder; `perturbed` nudges B's squirmer velocities from frame 5000 on by one
/// unit in the last place and every u value of its checkpoint.
fn write_run(dir: &Path, perturbed: bool) {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("run.toml"), "[time]\ndt = 0.002\n").unwrap();
    let layout = ChannelLayout {
        plane_names: vec!["mid_z".into()],
        foxglove: false,
        squirmer_radius: 1.0,
        obstacle_shapes: vec![BodyShape::Sphere { radius: 1.5 }],
    };
    let mut writer =
        SegmentWriter::create(&segment_path(dir, 0), &log_support::metadata(), &layout, &ChannelSequences::new())
            .unwrap();
    let mut random = Random::new(7);
    for step in 1..=FRAMES {
        writer.write_diagnostics(&diagnostics(step, &mut random)).unwrap();
        let mut record = particles(step, SQUIRMERS, &mut random);
        if perturbed && step > FRAMES / 2 {
            for particle in &mut record.particles {
                particle.velocity[0] = f64::from_bits(particle.velocity[0].to_bits() ^ 1);
            }
        }
        writer.write_particles(&record).unwrap();
        let mut obstacle = obstacles(step, &mut random);
        obstacle.obstacles.truncate(1);
        obstacle.obstacles[0].shape = "sphere".into();
        writer.write_obstacles(&obstacle).unwrap();
        if step.is_multiple_of(10) {
            writer.write_field(&plane(step, &mut random)).unwrap();
        }
        if step.is_multiple_of(1000) {
            writer.flush().unwrap();
        }
    }
    writer.finish().unwrap();

    let mut random = Random::new(11);
    let field = |random: &mut Random, nudge: bool| {
        let mut bytes = Vec::with_capacity((24 + 8 * CELLS * CELLS * CELLS) as usize);
        for _ in 0..3 {
            bytes.extend_from_slice(&CELLS.to_le_bytes());
        }
        for _ in 0..CELLS * CELLS * CELLS {
            let value = random.unit();
            let value = if nudge { f64::from_bits(value.to_bits() ^ 1) } else { value };
            bytes.extend_from_slice(&value.to_le_bytes());
        }
        bytes
    };
    let mut clock = Vec::new();
    for value in [FRAMES.to_le_bytes(), (FRAMES as f64 * 0.002).to_le_bytes(), 3u64.to_le_bytes()] {
        clock.extend_from_slice(&value);
    }
    let mut velocity = field(&mut random, perturbed);
    velocity.extend(field(&mut random, false));
    velocity.extend(field(&mut random, false));
    let pressure = field(&mut random, false);
    let mut previous = 1u64.to_le_bytes().to_vec();
    for _ in 0..3 {
        previous.extend(field(&mut random, false));
    }
    let mut bodies = u64::from(SQUIRMERS + 1).to_le_bytes().to_vec();
    for _ in 0..=SQUIRMERS {
        for _ in 0..25 {
            bodies.extend_from_slice(&random.unit().to_le_bytes());
        }
        bodies.extend_from_slice(&POINTS_PER_BODY.to_le_bytes());
        for _ in 0..3 * POINTS_PER_BODY {
            bodies.extend_from_slice(&random.unit().to_le_bytes());
        }
    }
    let sequences = ChannelSequences::new().to_bytes();
    let parts: Vec<(&str, &[u8])> = vec![
        ("clock", &clock),
        ("velocity", &velocity),
        ("pressure", &pressure),
        ("previous_convection", &previous),
        ("bodies", &bodies),
        ("log_sequences", &sequences),
    ];
    squirm::checkpoint::write_atomic(&dir.join("checkpoints"), FRAMES, FRAMES as f64 * 0.002, "benchmark", |sink| {
        for (name, bytes) in parts {
            sink.part(name, bytes);
        }
    })
    .unwrap();
}

#[test]
#[ignore = "benchmark: run with --ignored --nocapture"]
fn diff_of_two_ten_thousand_frame_runs_with_128_cubed_checkpoints() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("diff-benchmark");
    let (a, b) = (root.join("a"), root.join("b"));
    let keep = std::env::var_os("SQUIRM_BENCHMARK_KEEP").is_some();
    let built = Instant::now();
    if !(keep && a.join("checkpoints").exists() && b.join("checkpoints").exists()) {
        write_run(&a, false);
        write_run(&b, true);
    }
    let megabytes = |path: PathBuf| std::fs::metadata(path).unwrap().len() as f64 / 1e6;
    println!(
        "each run: log segment {:.0} MB, checkpoint {:.0} MB",
        megabytes(segment_path(&a, 0)),
        megabytes(a.join("checkpoints").join(squirm::checkpoint::file_name(FRAMES)))
    );
    println!("wrote two run folders in {:.1} s", built.elapsed().as_secs_f64());
    for (label, other) in [("identical (A vs A)", &a), ("differing (A vs B)", &b)] {
        let started = Instant::now();
        let output = Command::new(env!("CARGO_BIN_EXE_squirm"))
            .args(["diff", a.to_str().unwrap(), other.to_str().unwrap()])
            .output()
            .unwrap();
        let seconds = started.elapsed().as_secs_f64();
        let stdout = String::from_utf8_lossy(&output.stdout);
        println!("{label}: exit {:?} in {seconds:.1} s; {}", output.status.code(), stdout.lines().last().unwrap_or(""));
        assert!(output.stderr.is_empty(), "{}", String::from_utf8_lossy(&output.stderr));
        assert_eq!(output.status.code(), Some(if other == &a { 0 } else { 1 }), "{stdout}");
        assert!(seconds < 60.0, "diff took {seconds:.1} s, the target is well under a minute");
    }
    if !keep {
        let _ = std::fs::remove_dir_all(&root);
    }
}
