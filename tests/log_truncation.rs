//! Torn and damaged segments: a segment cut at any byte offset is read up to its last complete
//! chunk, with a warning, and repaired into a valid file; damaged or random bytes give errors,
//! never a panic.

mod log_support;

use log_support::*;
use squirm::log::{ChannelSequences, describe_log, read_run_log, repair_segment, segment_path, verify_segment};
use std::path::Path;

/// Byte offsets at which each message-holding chunk of a finished segment ends, from the
/// segment's own chunk index (read with the mcap crate).
fn message_chunk_ends(bytes: &[u8]) -> Vec<u64> {
    let summary = mcap::Summary::read(bytes).expect("summary").expect("segment has a summary");
    let mut ends: Vec<u64> = summary
        .chunk_indexes
        .iter()
        .filter(|index| !index.message_index_offsets.is_empty())
        .map(|index| index.chunk_start_offset + index.chunk_length)
        .collect();
    ends.sort();
    ends
}

fn write_cut(dir: &Path, bytes: &[u8]) {
    std::fs::write(segment_path(dir, 0), bytes).expect("write cut segment");
}

#[test]
fn truncated_segments_return_their_complete_chunks() {
    // One chunk per logged step, so the complete prefix at a cut is exactly the steps whose
    // chunk ends at or before it.
    let source = fresh_dir("truncated_source");
    let (logged, _) =
        write_segment(&segment_path(&source, 0), (0..12).map(|k| 10 * k), 3, true, true, &ChannelSequences::new(), 9);
    let bytes = std::fs::read(segment_path(&source, 0)).expect("read");
    let ends = message_chunk_ends(&bytes);
    assert_eq!(ends.len(), 12);
    let mut cuts: Vec<usize> = (0..bytes.len()).step_by(41).collect();
    for end in &ends {
        cuts.extend([*end as usize - 1, *end as usize, *end as usize + 1]);
    }
    cuts.extend([0, 1, 7, 8, 9, bytes.len() - 1]);
    let dir = fresh_dir("truncated_cuts");
    for cut in cuts {
        write_cut(&dir, &bytes[..cut]);
        let log = read_run_log(&dir).unwrap_or_else(|error| panic!("cut at {cut}: {error}"));
        let complete = ends.iter().filter(|end| **end as usize <= cut).count();
        assert_eq!(log.diagnostics.len(), complete, "cut at {cut}");
        assert_eq!(bits(&log.diagnostics), bits(&logged.diagnostics[..complete]), "cut at {cut}");
        assert_eq!(bits(&log.particles), bits(&logged.particles[..complete]), "cut at {cut}");
        assert_eq!(bits(&log.obstacles), bits(&logged.obstacles[..complete]), "cut at {cut}");
        assert_eq!(log.warnings.len(), 1, "cut at {cut}: a torn segment is reported");
        assert!(log.warnings[0].contains("segment-0000.mcap"), "{}", log.warnings[0]);
        assert!(!log.segments[0].complete);
        describe_log(&dir).unwrap_or_else(|error| panic!("describe, cut at {cut}: {error}"));
        assert!(verify_segment(&segment_path(&dir, 0)).is_err(), "verify refuses a cut at {cut}");
    }
}

#[test]
fn repair_rewrites_a_torn_segment_as_a_valid_indexed_file() {
    let source = fresh_dir("repair_source");
    write_segment(&segment_path(&source, 0), (0..10).map(|k| 10 * k), 4, true, true, &ChannelSequences::new(), 21);
    let bytes = std::fs::read(segment_path(&source, 0)).expect("read");
    let ends = message_chunk_ends(&bytes);
    let dir = fresh_dir("repair_cut");
    for cut in [ends[5] as usize + 40, ends[0] as usize - 3, 20, 3, bytes.len() - 5] {
        write_cut(&dir, &bytes[..cut]);
        let torn = read_run_log(&dir).expect("read torn");
        let report = repair_segment(&segment_path(&dir, 0)).expect("repair");
        assert!(!report.already_complete);
        assert_eq!(report.messages_kept, torn.segments[0].messages, "cut at {cut}");
        let verified = verify_segment(&segment_path(&dir, 0)).expect("repaired segment verifies");
        assert_eq!(verified.messages, report.messages_kept);
        let repaired = read_run_log(&dir).expect("read repaired");
        assert!(repaired.warnings.is_empty());
        assert_eq!(bits(&repaired.particles), bits(&torn.particles));
        assert_eq!(bits(&repaired.fields), bits(&torn.fields));
        let leftovers: Vec<_> = std::fs::read_dir(dir.join("log")).expect("list").collect();
        assert_eq!(leftovers.len(), 1, "no temporary file is left behind");
    }
    // A complete segment is verified, never rewritten.
    let before = std::fs::read(segment_path(&source, 0)).expect("read");
    let report = repair_segment(&segment_path(&source, 0)).expect("repair complete");
    assert!(report.already_complete);
    assert_eq!(std::fs::read(segment_path(&source, 0)).expect("read"), before);
}

#[test]
fn every_flipped_byte_fails_verify() {
    // Every byte of a finished segment is covered by a CRC, a magic or a structural check.
    // Flipped: every byte of the head (magic, header, metadata) and the tail (summary,
    // footer, magic), and every 11th byte between (the chunks).
    let source = fresh_dir("flip_source");
    write_segment(&segment_path(&source, 0), [0, 10], 2, false, false, &ChannelSequences::new(), 4);
    let bytes = std::fs::read(segment_path(&source, 0)).expect("read");
    let dir = fresh_dir("flip");
    let path = segment_path(&dir, 0);
    let positions = (0..bytes.len())
        .filter(|position| *position < 300 || *position + 400 > bytes.len() || position.is_multiple_of(11));
    for position in positions {
        let mut damaged = bytes.clone();
        damaged[position] ^= 0x20;
        std::fs::write(&path, &damaged).expect("write");
        assert!(verify_segment(&path).is_err(), "flip at byte {position} of {} passed verify", bytes.len());
        // The reader may accept a flip it cannot see (an index byte), but never panics.
        let _ = read_run_log(&dir);
    }
}

#[test]
fn random_bytes_never_panic() {
    let source = fresh_dir("random_source");
    write_segment(&segment_path(&source, 0), [0, 10, 20], 2, true, true, &ChannelSequences::new(), 6);
    let valid = std::fs::read(segment_path(&source, 0)).expect("read");
    let dir = fresh_dir("random");
    let path = segment_path(&dir, 0);
    let mut random = Random::new(77);
    for case in 0..400 {
        let length = (random.next_u64() % 4096) as usize;
        let mut bytes: Vec<u8> = (0..length).map(|_| random.next_u64() as u8).collect();
        match case % 4 {
            // Valid magic, random records.
            1 => bytes.splice(0..0, mcap::MAGIC.iter().copied()).for_each(drop),
            // A valid prefix, then garbage.
            2 => {
                let keep = (random.next_u64() as usize) % valid.len();
                bytes.splice(0..0, valid[..keep].iter().copied()).for_each(drop);
            }
            // A valid file with random bytes overwritten in place.
            3 => {
                let mut damaged = valid.clone();
                for _ in 0..1 + random.next_u64() % 8 {
                    let at = (random.next_u64() as usize) % damaged.len();
                    damaged[at] = random.next_u64() as u8;
                }
                bytes = damaged;
            }
            _ => {}
        }
        std::fs::write(&path, &bytes).expect("write");
        let _ = read_run_log(&dir);
        let _ = describe_log(&dir);
        let _ = verify_segment(&path);
        let _ = repair_segment(&path);
    }
}
