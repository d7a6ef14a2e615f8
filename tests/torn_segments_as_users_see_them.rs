//! A torn segment as a user meets it on the command line: `squirm info` describes what can be
//! recovered from it (chunks, steps, time span) and says it is torn, where it used to refuse the
//! file; a segment that lost only its closing magic is said to, not to lack its summary and
//! footer; and a file that ends inside a record (a writer that stopped early) is told apart
//! from one with a damaged chunk followed by valid data (damage), where both used to be said
//! to have stopped early.

mod log_support;

use log_support::*;
use squirm::log::{ChannelSequences, read_run_log, segment_path};
use std::path::Path;
use std::process::{Command, Output};

fn squirm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_squirm")).args(args).output().expect("run squirm")
}

fn text(path: &Path) -> &str {
    path.to_str().expect("UTF-8 path")
}

#[test]
fn info_describes_what_a_torn_segment_holds() {
    let source = fresh_dir("info_torn_source");
    write_segment(&segment_path(&source, 0), (0..9).map(|k| 10 * k), 2, true, true, &ChannelSequences::new(), 4);
    let bytes = std::fs::read(segment_path(&source, 0)).expect("read");
    let complete = squirm(&["info", text(&segment_path(&source, 0))]);
    assert!(complete.status.success());
    assert!(String::from_utf8_lossy(&complete.stdout).contains(": complete, "));

    let dir = fresh_dir("info_torn_cut");
    std::fs::create_dir_all(dir.join("log")).expect("log folder");
    let torn = segment_path(&dir, 0);
    std::fs::write(&torn, &bytes[..bytes.len() / 3]).expect("write torn copy");
    let log = read_run_log(&dir).expect("squirm reads the torn segment");
    let (first, last) = (log.particles[0].step, log.particles[log.particles.len() - 1].step);
    assert!(last < 80, "the cut should lose steps");
    let output = squirm(&["info", text(&torn)]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}{}", String::from_utf8_lossy(&output.stderr));
    assert!(stdout.contains(": torn, "), "{stdout}");
    assert!(
        stdout.contains(&format!("steps {first} to {last}, t = {} to {}", time_of(first), time_of(last))),
        "{stdout}"
    );
    let particles_line = format!("{} messages, steps {first} to {last}", log.particles.len());
    assert!(stdout.lines().any(|line| line.contains("/particles") && line.ends_with(&particles_line)), "{stdout}");
    assert!(stdout.lines().any(|line| line.starts_with("torn: ")), "{stdout}");

    let output = squirm(&["info", "--json", text(&torn)]);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    assert_eq!(json["complete"], false);
    assert_eq!(json["last_time"].as_f64(), Some(time_of(last)));
}

#[test]
fn a_segment_missing_only_its_closing_magic_says_so() {
    let source = fresh_dir("closing_magic_source");
    write_segment(&segment_path(&source, 0), (0..3).map(|k| 10 * k), 2, false, false, &ChannelSequences::new(), 8);
    let bytes = std::fs::read(segment_path(&source, 0)).expect("read");
    let dir = fresh_dir("closing_magic_cut");
    for (lost, kept) in [(8, 0), (3, 5)] {
        let path = dir.join(format!("lost-{lost}.mcap"));
        std::fs::write(&path, &bytes[..bytes.len() - lost]).expect("write cut copy");
        let output = squirm(&["verify", text(&path)]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains(&format!("the closing magic after them is not ({kept} of its 8 bytes)")), "{stderr}");
        assert!(!stderr.contains("no summary"), "{stderr}");
        let output = squirm(&["info", text(&path)]);
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(output.status.success() && stdout.contains(": torn, ") && stdout.contains("closing magic"), "{stdout}");
    }
    // Cut inside the footer: then summary and footer are what is missing.
    let path = dir.join("lost-20.mcap");
    std::fs::write(&path, &bytes[..bytes.len() - 20]).expect("write cut copy");
    let stderr = String::from_utf8_lossy(&squirm(&["verify", text(&path)]).stderr).into_owned();
    assert!(stderr.contains("no summary and footer"), "{stderr}");
}

/// A segment of one chunk per step, without its summary and footer, cut inside its last chunk.
fn torn_tail(name: &str) -> (std::path::PathBuf, Vec<(usize, usize)>, Vec<u8>) {
    let source = fresh_dir(&format!("{name}_source"));
    write_segment(&segment_path(&source, 0), (0..8).map(|k| 10 * k), 2, false, true, &ChannelSequences::new(), 5);
    let mut bytes = std::fs::read(segment_path(&source, 0)).expect("read");
    let chunks = chunk_records(&bytes);
    assert!(chunks.len() >= 6, "{} chunks", chunks.len());
    let (last, last_length) = chunks[chunks.len() - 1];
    bytes.truncate(last + last_length / 2);
    (fresh_dir(name).join("segment.mcap"), chunks, bytes)
}

fn verify_and_info(path: &Path) -> (String, String) {
    let verify = squirm(&["verify", text(path)]);
    assert_eq!(verify.status.code(), Some(1));
    let info = squirm(&["info", text(path)]);
    assert!(info.status.success(), "{}", String::from_utf8_lossy(&info.stderr));
    (String::from_utf8_lossy(&verify.stderr).into_owned(), String::from_utf8_lossy(&info.stdout).into_owned())
}

#[test]
fn a_writer_that_stopped_early_is_said_to_have() {
    let (path, _, bytes) = torn_tail("stopped_early");
    std::fs::write(&path, &bytes).expect("write");
    let (verify, info) = verify_and_info(&path);
    assert!(verify.contains("torn: the writing process stopped early (no summary and footer)"), "{verify}");
    assert!(!verify.contains("corrupt"), "{verify}");
    assert!(info.lines().any(|line| line.starts_with("torn: the writing process stopped early;")), "{info}");
    assert!(!info.contains("corrupt"), "{info}");
}

#[test]
fn a_damaged_chunk_followed_by_valid_data_is_said_to_be_damage() {
    let (path, chunks, mut bytes) = torn_tail("damaged_middle");
    let (offset, length) = chunks[2];
    bytes[offset + length / 2] ^= 0xff;
    std::fs::write(&path, &bytes).expect("write");
    let (verify, info) = verify_and_info(&path);
    let damage =
        "1 damaged chunks with valid data after them, which is damage to the file, not a writer that stopped early";
    assert!(verify.contains(&format!("corrupt: {damage}: bytes {offset}..")), "{verify}");
    assert!(!verify.contains("torn: the writing process stopped early"), "{verify}");
    assert!(
        info.lines().any(|line| line.starts_with("corrupt: 1 damaged chunks have valid data after them")),
        "{info}"
    );
    assert!(info.contains(&format!("corrupt segment: {damage}")), "{info}");
}
