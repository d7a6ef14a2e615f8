//! An independent reader accepts squirm's segments: the Python `mcap` package decodes every
//! channel, every message validates against its schema file in `schemas/` (whose bytes the
//! schema records must hold), and the counts match what was logged. The reader comes from
//! `tests/python_env` (a virtual environment built on first use); without Python 3 or PyPI the
//! test fails, rather than skips.

mod log_support;
mod python_env;

use log_support::*;
use squirm::log::{ChannelSequences, segment_path};
use std::process::Command;

fn check_with_python(path: &std::path::Path, expectations: &[(&str, usize)]) {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/check_mcap.py");
    let mut command = Command::new(python_env::python());
    command.arg(script).arg(path);
    for (topic, count) in expectations {
        command.arg("--expect").arg(format!("{topic}={count}"));
    }
    let output = command.output().unwrap_or_else(|error| panic!("cannot run the test environment's python: {error}"));
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "check_mcap.py failed ({}):\n{stdout}{stderr}", output.status);
    assert!(stdout.contains("ok: "), "{stdout}");
}

#[test]
fn python_mcap_reader_decodes_and_validates_every_channel() {
    let dir = fresh_dir("python_reader_foxglove");
    let path = segment_path(&dir, 0);
    let steps = 9;
    let (logged, _) = write_segment(&path, (0..steps).map(|k| 10 * k), 6, true, false, &ChannelSequences::new(), 31);
    let fields = logged.fields["mid_z"].len();
    check_with_python(
        &path,
        &[
            ("/diagnostics", steps as usize),
            ("/particles", steps as usize),
            ("/obstacles", steps as usize),
            ("/fields/mid_z", fields),
            ("/fields/side_y", fields),
            ("/foxglove/scene", 2 * steps as usize),
            ("/foxglove/grid/mid_z", fields),
            ("/foxglove/grid/side_y", fields),
        ],
    );
}

#[test]
fn python_mcap_reader_accepts_a_resumed_segment_and_a_repaired_one() {
    // The second segment of a resumed run starts its sequences where the checkpoint left them;
    // a torn segment after repair is a valid file for other readers too.
    let dir = fresh_dir("python_reader_resumed");
    let (_, sequences) =
        write_segment(&segment_path(&dir, 0), [0, 10, 20], 2, false, true, &ChannelSequences::new(), 1);
    let second = segment_path(&dir, 1);
    write_segment(&second, [20, 30], 2, false, true, &sequences, 2);
    check_with_python(&second, &[("/particles", 2), ("/fields/mid_z", 1)]);

    let bytes = std::fs::read(segment_path(&dir, 0)).expect("read");
    let torn = segment_path(&dir, 2);
    std::fs::write(&torn, &bytes[..bytes.len() * 2 / 3]).expect("write torn copy");
    let report = squirm::log::repair_segment(&torn).expect("repair");
    assert!(!report.already_complete);
    check_with_python(&torn, &[]);
}

/// The README's Python recipe (`tests/python/read_segment.py`) reads every message of every
/// complete chunk of a torn segment, as squirm's own reader does, and the whole of a complete
/// one. (Python's readers in their default log-time order yield nothing from a torn file.)
#[test]
fn the_readme_python_recipe_reads_a_torn_segment() {
    let dir = fresh_dir("python_recipe_torn");
    write_segment(&segment_path(&dir, 0), (0..8).map(|k| 10 * k), 2, false, true, &ChannelSequences::new(), 3);
    let complete = std::fs::read(segment_path(&dir, 0)).expect("read");
    let torn_dir = fresh_dir("python_recipe_torn_cut");
    std::fs::create_dir_all(torn_dir.join("log")).expect("log folder");
    std::fs::write(segment_path(&torn_dir, 0), &complete[..complete.len() * 2 / 3]).expect("write torn copy");
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/read_segment.py");
    for run in [&dir, &torn_dir] {
        let log = squirm::log::read_run_log(run).expect("squirm reads it");
        let output =
            Command::new(python_env::python()).arg(script).arg(segment_path(run, 0)).output().expect("run python");
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(output.status.success(), "{stdout}{}", String::from_utf8_lossy(&output.stderr));
        let steps: Vec<u64> = log.particles.iter().map(|record| record.step).collect();
        assert!(!steps.is_empty());
        let expected = format!("/particles {} {} {}", steps.len(), steps[0], steps[steps.len() - 1]);
        assert!(stdout.lines().any(|line| line == expected), "{expected} not in:\n{stdout}");
    }
}
