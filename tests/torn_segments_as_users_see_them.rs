//! A torn segment as a user meets it on the command line: `squirm info` describes what can be
//! recovered from it (chunks, steps, time span) and says it is torn, where it used to refuse the
//! file; and a segment that lost only its closing magic is said to, not to lack its summary and
//! footer.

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
