//! What the writer is handed is, bitwise, what the reader returns; resumed runs are
//! de-duplicated keeping the later copy; non-finite values never reach the file; time stamps
//! and sequences follow the documented rule.

mod log_support;

use log_support::*;
use squirm::geometry::Axis;
use squirm::log::{
    ChannelSequences, LogError, SegmentWriter, describe_log, log_time_nanoseconds, read_run_log, segment_path,
    verify_segment,
};

#[test]
fn round_trip_is_bitwise() {
    // Tolerance: none. Floats include 0.1 + 0.2, 1e-300, -0.0, subnormals and f64::MAX, and
    // are compared by their shortest round-trip text, which differs for any bit change.
    let dir = fresh_dir("round_trip_is_bitwise");
    let steps: Vec<u64> = (0..40).map(|k| 10 * k).collect();
    let (logged, _) =
        write_segment(&segment_path(&dir, 0), steps.clone(), 7, true, false, &ChannelSequences::new(), 11);
    let log = read_run_log(&dir).expect("read the log");
    assert!(log.warnings.is_empty(), "{:?}", log.warnings);
    assert_eq!(bits(&log.diagnostics), bits(&logged.diagnostics));
    assert_eq!(bits(&log.particles), bits(&logged.particles));
    assert_eq!(bits(&log.obstacles), bits(&logged.obstacles));
    assert_eq!(bits(&log.fields), bits(&logged.fields));
    let negative_zero = log
        .particles
        .iter()
        .flat_map(|record| &record.particles)
        .any(|particle| particle.velocity.iter().any(|value| *value == 0.0 && value.is_sign_negative()));
    assert!(negative_zero, "the synthetic records should hold a -0.0 somewhere");
    let report = verify_segment(&segment_path(&dir, 0)).expect("verify");
    assert!(report.complete);
    assert_eq!(report.channels["/particles"].messages, 40);
    assert_eq!(report.channels["/foxglove/scene"].messages, 80);
    assert_eq!(report.channels["/fields/mid_z"].messages, 20);
    assert_eq!(report.channels["/foxglove/grid/side_y"].messages, 20);
    assert_eq!(report.version.as_deref(), Some("0.1.0-test"));
}

#[test]
fn resumed_steps_are_deduplicated_keeping_the_later_copy() {
    // A run logged steps 0..=150 and was resumed from its checkpoint at step 100: the second
    // segment logs 100..=250 again with different (seeded) values, so which copy was kept shows.
    let dir = fresh_dir("resumed_steps_are_deduplicated");
    let (first, sequences) =
        write_segment(&segment_path(&dir, 0), (0..=15).map(|k| 10 * k), 3, false, true, &ChannelSequences::new(), 1);
    let (second, resumed_sequences) =
        write_segment(&segment_path(&dir, 1), (10..=25).map(|k| 10 * k), 3, false, true, &sequences, 2);
    let log = read_run_log(&dir).expect("read the log");
    let steps: Vec<u64> = log.diagnostics.iter().map(|record| record.step).collect();
    assert_eq!(steps, (0..=25).map(|k| 10 * k).collect::<Vec<_>>());
    assert_eq!(bits(&log.particles[..10]), bits(&first.particles[..10]));
    assert_eq!(bits(&log.particles[10..]), bits(&second.particles));
    assert_eq!(bits(&log.diagnostics[10..]), bits(&second.diagnostics));
    assert_eq!(log.fields["mid_z"].len(), 8 + 8 - 3); // even k over both, 100..=140 once
    assert_eq!(log.segments.len(), 2);
    // Sequences run on across the resume: 16 messages per channel in each segment.
    assert_eq!(sequences.next("/particles"), 16);
    assert_eq!(resumed_sequences.next("/particles"), 32);
    let info = describe_log(&dir).expect("describe");
    let particles = &info.channels["/particles"];
    assert_eq!((particles.messages, particles.steps), (32, Some(26)));
    assert_eq!((particles.first_step, particles.last_step), (Some(0), Some(250)));
    let text = info.to_string();
    assert!(text.contains("segment-0001.mcap") && text.contains("26 steps from 0 to 250"), "{text}");
    let json = serde_json::to_value(&info).expect("info serializes");
    assert_eq!(json["channels"]["/diagnostics"]["steps"], 26);
}

#[test]
fn log_time_and_sequence_follow_the_documented_rule() {
    // Read with the mcap crate's own reader, independent of squirm's.
    let dir = fresh_dir("log_time_and_sequence");
    let mut start = ChannelSequences::new();
    start.set("/diagnostics", 500);
    let path = segment_path(&dir, 0);
    let (logged, _) = write_segment(&path, (1..=5).map(|k| 7 * k), 2, true, false, &start, 3);
    let bytes = std::fs::read(&path).expect("read segment");
    let mut diagnostics = Vec::new();
    for message in mcap::MessageStream::new(&bytes).expect("mcap stream") {
        let message = message.expect("message");
        assert_eq!(message.log_time, message.publish_time);
        if message.channel.topic == "/diagnostics" {
            diagnostics.push((message.sequence, message.log_time));
        }
    }
    let expected: Vec<(u32, u64)> = logged
        .diagnostics
        .iter()
        .enumerate()
        .map(|(k, record)| (500 + k as u32, log_time_nanoseconds(record.time).expect("time")))
        .collect();
    assert_eq!(diagnostics, expected);
    assert_eq!(log_time_nanoseconds(0.014), Some(14_000_000));
    assert_eq!(log_time_nanoseconds(-1.0), None);
    assert_eq!(log_time_nanoseconds(f64::NAN), None);
    assert_eq!(log_time_nanoseconds(1e11), None);
}

#[test]
fn non_finite_values_are_refused_naming_the_field() {
    let dir = fresh_dir("non_finite_values_are_refused");
    let path = segment_path(&dir, 0);
    let mut random = Random::new(5);
    let mut writer =
        SegmentWriter::create(&path, &metadata(), &layout(true), &ChannelSequences::new()).expect("create");
    let mut record = particles(10, 5, &mut random);
    record.particles[3].velocity[1] = f64::NAN;
    let error = writer.write_particles(&record).expect_err("NaN refused");
    assert!(matches!(error, LogError::NonFinite { .. }));
    let text = error.to_string();
    assert!(text.contains("particles[3].velocity[1]") && text.contains("segment-0000.mcap"), "{text}");
    let mut plane = field(10, "mid_z", Axis::Z, [2, 2], &mut random);
    plane.p = vec![0.0, f64::INFINITY, 0.0, 0.0];
    let text = writer.write_field(&plane).expect_err("infinity refused").to_string();
    assert!(text.contains("p[1]"), "{text}");
    let mut diagnostics_record = diagnostics(10, &mut random);
    diagnostics_record.cfl = f64::NEG_INFINITY;
    assert!(writer.write_diagnostics(&diagnostics_record).unwrap_err().to_string().contains("cfl"));
    let unknown_plane = field(10, "nowhere", Axis::Z, [2, 2], &mut random);
    assert!(writer.write_field(&unknown_plane).unwrap_err().to_string().contains("nowhere"));
    let mut short_plane = field(10, "mid_z", Axis::Z, [2, 2], &mut random);
    short_plane.size = [3, 2];
    assert!(writer.write_field(&short_plane).is_err());
    writer.finish().expect("finish");
    let report = verify_segment(&path).expect("verify");
    assert_eq!(report.messages, 0, "nothing refused reached the file");
}

#[test]
fn an_existing_segment_is_never_overwritten() {
    let dir = fresh_dir("existing_segment_not_overwritten");
    let path = segment_path(&dir, 0);
    write_segment(&path, [0], 1, false, false, &ChannelSequences::new(), 1);
    let before = std::fs::read(&path).expect("read");
    let result = SegmentWriter::create(&path, &metadata(), &layout(false), &ChannelSequences::new());
    assert!(matches!(result, Err(LogError::Io { .. })));
    assert_eq!(std::fs::read(&path).expect("read"), before);
}

#[test]
fn channel_sequences_bytes_round_trip_and_refuse_damage() {
    let mut table = ChannelSequences::new();
    table.set("/particles", 17);
    table.set("/diagnostics", 4_000_000_000);
    table.set("/fields/mid_z", 2);
    let bytes = table.to_bytes();
    assert_eq!(ChannelSequences::from_bytes(&bytes).expect("decode"), table);
    for cut in 0..bytes.len() {
        assert!(ChannelSequences::from_bytes(&bytes[..cut]).is_err(), "cut at {cut}");
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(ChannelSequences::from_bytes(&longer).is_err());
    assert_eq!(
        ChannelSequences::from_bytes(&ChannelSequences::new().to_bytes()).expect("empty"),
        ChannelSequences::new()
    );
}

#[test]
fn a_run_folder_without_segments_is_an_error_naming_it() {
    let dir = fresh_dir("no_segments");
    let text = read_run_log(&dir).expect_err("no segments").to_string();
    assert!(text.contains("log") && text.contains("no log segments"), "{text}");
}
