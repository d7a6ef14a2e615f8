//! Writer throughput: 200 squirmers, three obstacles, diagnostics every logged step and a
//! 256 x 256 field plane every 10th, with and without the Foxglove channels. Prints MB/s and
//! bytes per logged step; run with
//! `cargo test --release --test log_throughput -- --ignored --nocapture`.

mod log_support;

use log_support::*;
use squirm::log::{ChannelSequences, SegmentWriter, segment_path};
use std::time::Instant;

#[test]
#[ignore = "benchmark: prints numbers, asserts nothing about speed"]
fn writer_throughput_for_200_squirmers() {
    const LOGGED_STEPS: u64 = 300;
    for foxglove in [false, true] {
        let dir = fresh_dir(&format!("throughput_{foxglove}"));
        let path = segment_path(&dir, 0);
        let mut random = Random::new(1);
        // Realistic magnitudes: unit-scale values with full mantissas, not the tricky set.
        let mut records = Vec::new();
        for k in 0..LOGGED_STEPS {
            let step = 10 * k;
            let mut particles_record = particles(step, 200, &mut random);
            for particle in &mut particles_record.particles {
                for vector in [&mut particle.position, &mut particle.velocity, &mut particle.force_hydro] {
                    *vector = [random.unit() * 16.0, random.unit(), random.unit()];
                }
            }
            let plane = k.is_multiple_of(10).then(|| {
                let mut record = field(step, "mid_z", squirm::geometry::Axis::Z, [1, 1], &mut random);
                record.size = [256, 256];
                let mut array = || (0..256 * 256).map(|_| random.unit()).collect::<Vec<f64>>();
                (record.u, record.v, record.w, record.p, record.solid) = (array(), array(), array(), array(), array());
                record
            });
            records.push((diagnostics(step, &mut random), particles_record, obstacles(step, &mut random), plane));
        }
        let mut payload_bytes = 0usize;
        let started = Instant::now();
        let mut writer =
            SegmentWriter::create(&path, &metadata(), &layout(foxglove), &ChannelSequences::new()).expect("create");
        let mut particle_seconds = 0.0;
        for (k, (diagnostics_record, particles_record, obstacles_record, plane)) in records.iter().enumerate() {
            writer.write_diagnostics(diagnostics_record).expect("diagnostics");
            let particle_start = Instant::now();
            writer.write_particles(particles_record).expect("particles");
            particle_seconds += particle_start.elapsed().as_secs_f64();
            writer.write_obstacles(obstacles_record).expect("obstacles");
            payload_bytes += serde_json::to_vec(diagnostics_record).unwrap().len()
                + serde_json::to_vec(particles_record).unwrap().len()
                + serde_json::to_vec(obstacles_record).unwrap().len();
            if let Some(plane) = plane {
                writer.write_field(plane).expect("field");
                payload_bytes += serde_json::to_vec(plane).unwrap().len();
            }
            if k % 100 == 99 {
                writer.flush().expect("flush");
            }
        }
        writer.finish().expect("finish");
        let seconds = started.elapsed().as_secs_f64();
        let file_bytes = std::fs::metadata(&path).expect("size").len() as f64;
        println!(
            "foxglove={foxglove}: {LOGGED_STEPS} logged steps in {seconds:.3} s ({:.2} ms per logged step, \
             /particles {:.2} ms); squirm payload {:.1} MB/s; file {:.1} MB/s; {:.0} bytes per logged step \
             in the file ({:.0} of squirm JSON payload before compression)",
            1e3 * seconds / LOGGED_STEPS as f64,
            1e3 * particle_seconds / LOGGED_STEPS as f64,
            payload_bytes as f64 / seconds / 1e6,
            file_bytes / seconds / 1e6,
            file_bytes / LOGGED_STEPS as f64,
            payload_bytes as f64 / LOGGED_STEPS as f64,
        );
    }
}
