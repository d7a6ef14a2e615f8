//! Regression: a segment's first chunk held only the schema and channel records, so its
//! `message_start_time` was 0 and Foxglove (which starts the timeline at the smallest chunk
//! start) showed a resumed segment from t = 0. Every chunk's time range now comes from its own
//! messages, and the channel declarations still come first, in the first chunk, so a segment
//! torn after it still declares every channel.

mod log_support;

use log_support::*;
use squirm::log::{ChannelSequences, log_time_nanoseconds, repair_segment, segment_path, verify_segment};

#[test]
fn every_chunk_starts_at_its_first_message_also_in_a_resumed_segment() {
    let dir = fresh_dir("chunk_times_from_messages");
    let path = segment_path(&dir, 1);
    // A resumed segment: steps 500..=600, one chunk per logged step.
    write_segment(&path, (50..=60).map(|k| 10 * k), 3, true, true, &ChannelSequences::new(), 5);
    let bytes = std::fs::read(&path).expect("read");
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("a summary");
    assert!(summary.chunk_indexes.len() >= 11, "{} chunks", summary.chunk_indexes.len());
    let first = log_time_nanoseconds(time_of(500)).expect("log time");
    assert!(first > 0);
    for index in &summary.chunk_indexes {
        let times: Vec<u64> = summary
            .stream_chunk(&bytes, index)
            .expect("chunk")
            .map(|message| message.expect("message").log_time)
            .collect();
        assert!(!times.is_empty(), "a chunk without messages at offset {}", index.chunk_start_offset);
        assert_eq!(index.message_start_time, *times.iter().min().expect("a time"));
        assert_eq!(index.message_end_time, *times.iter().max().expect("a time"));
    }
    let earliest = summary.chunk_indexes.iter().map(|index| index.message_start_time).min();
    assert_eq!(earliest, Some(first));
    assert_eq!(summary.stats.as_ref().map(|stats| stats.message_start_time), Some(first));

    // Torn right after the first chunk: the declarations are in it, so the repaired segment
    // has every channel.
    let mut offsets: Vec<u64> = summary.chunk_indexes.iter().map(|index| index.chunk_start_offset).collect();
    offsets.sort();
    let torn = dir.join("segment-0002.mcap");
    std::fs::write(&torn, &bytes[..offsets[1] as usize]).expect("write torn copy");
    let repair = repair_segment(&torn).expect("repair");
    assert!(!repair.already_complete);
    let report = verify_segment(&torn).expect("the repaired segment verifies");
    assert_eq!(report.channels["/diagnostics"].messages, 1);
    for topic in
        ["/diagnostics", "/particles", "/obstacles", "/fields/mid_z", "/foxglove/scene", "/foxglove/grid/side_y"]
    {
        assert!(report.channels.contains_key(topic), "{topic} not declared in {:?}", report.channels.keys());
    }
}
