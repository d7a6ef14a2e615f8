//! `squirm diff` on the real binary and tiny real runs (16^3 cells, 10 steps, two squirmers
//! 1.5 cells apart): a rerun, another thread count and a resumed run are identical (exit 0); a
//! changed collision range differs first where it must (exit 1); a last-digit change of Re is
//! within 1e-6 but not 1e-15; a torn segment is read as replay reads it; checkpoints and
//! segments compare alone; bad usage is one `error:` line and exit 2; neither folder is ever
//! modified.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::cli::{files_under, squirm};

/// Two squirmers side by side, swimming along y, with a surface gap of 0.75 = 1.5 cells: in
/// contact with the default collision range (2 cells), apart with a range of 1 cell.
const PAIR: &str = r#"
[domain]
length = [8.0, 8.0, 8.0]
cells = [16, 16, 16]
boundary = ["periodic", "periodic", "periodic"]
[time]
dt = 0.01
steps = 10
[[squirmers.list]]
position = [2.5, 4.0, 4.0]
orientation = [0.0, 1.0, 0.0]
[[squirmers.list]]
position = [5.25, 4.0, 4.0]
orientation = [0.0, 1.0, 0.0]
[output]
log_every = 1
field_every = 5
checkpoint_every = 5
"#;

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = common::cli::scratch("diff", name);
    std::fs::write(dir.join("pair.toml"), PAIR).unwrap();
    dir
}

/// Run the pair case into `dir/out` with extra arguments.
fn run(dir: &Path, out: &str, extra: &[&str]) -> PathBuf {
    let config = dir.join("pair.toml");
    let path = dir.join(out);
    let mut args = vec!["run", config.to_str().unwrap(), "--out", path.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    let output = squirm(&args);
    assert!(output.status.success(), "{}", text(&output.stderr));
    path
}

fn diff(a: &Path, b: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["diff", a.to_str().unwrap(), b.to_str().unwrap()];
    args.extend_from_slice(extra);
    squirm(&args)
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() { copy_dir(&path, &target) } else { std::fs::copy(&path, &target).map(|_| ()).unwrap() }
    }
}

/// Exit 0, the last stdout line the verdict `identical ...`, nothing on stderr.
fn assert_identical(output: &Output) {
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(0), "{stdout}{}", text(&output.stderr));
    assert!(stdout.lines().last().unwrap().starts_with("identical"), "{stdout}");
}

fn json(output: &Output) -> serde_json::Value {
    serde_json::from_slice(&output.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&output.stdout)))
}

#[test]
fn a_rerun_and_another_thread_count_are_identical_and_nothing_is_written() {
    let dir = scratch("rerun");
    let first = run(&dir, "first", &["--threads", "2"]);
    let rerun = run(&dir, "rerun", &["--threads", "2"]);
    let one_thread = run(&dir, "one_thread", &["--threads", "1"]);
    let before = (files_under(&first), files_under(&rerun));
    let output = diff(&first, &rerun, &[]);
    assert_identical(&output);
    assert!(text(&output.stderr).is_empty(), "{}", text(&output.stderr));
    assert!(text(&output.stdout).contains("checkpoint step 10: velocity.u: bitwise equal"));
    assert_eq!((files_under(&first), files_under(&rerun)), before, "diff must not modify either folder");
    assert_identical(&diff(&first, &one_thread, &[]));
    let report = json(&diff(&first, &one_thread, &["--json"]));
    assert_eq!(report["identical"], true);
    assert_eq!(report["checkpoint_steps"]["compared"], 10);
}

#[test]
fn a_resumed_run_is_identical_to_a_straight_one() {
    let dir = scratch("resume");
    let straight = run(&dir, "straight", &[]);
    // As if killed after logging step 10 but before its checkpoint: resume from step 5 logs
    // steps 6..10 again in a second segment, which the reader prefers.
    let resumed = dir.join("resumed");
    copy_dir(&straight, &resumed);
    std::fs::remove_file(resumed.join("checkpoints/step-00000010.ckpt")).unwrap();
    let output = squirm(&["resume", resumed.to_str().unwrap(), "--quiet"]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    assert!(resumed.join("log/segment-0001.mcap").exists());
    assert_identical(&diff(&straight, &resumed, &[]));
}

#[test]
fn a_torn_segment_is_read_up_to_its_last_complete_chunk_as_replay_reads_it() {
    let dir = scratch("torn");
    let whole = run(&dir, "whole", &[]);
    let torn = dir.join("torn");
    copy_dir(&whole, &torn);
    // Cut the segment inside its last chunk, steps 6 to 10 (a chunk closes at every checkpoint,
    // step 5, and after the first step), as a killed process leaves it.
    let segment = torn.join("log/segment-0000.mcap");
    let bytes = std::fs::read(&segment).unwrap();
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("a summary");
    let mut chunks: Vec<(u64, u64)> =
        summary.chunk_indexes.iter().map(|index| (index.chunk_start_offset, index.chunk_length)).collect();
    chunks.sort_unstable();
    let (start, length) = *chunks.last().unwrap();
    std::fs::write(&segment, &bytes[..(start + length / 2) as usize]).unwrap();
    let output = diff(&whole, &torn, &[]);
    let (stdout, stderr) = (text(&output.stdout), text(&output.stderr));
    assert_eq!(output.status.code(), Some(1), "{stdout}{stderr}");
    assert!(stderr.starts_with("warning: ") && stderr.contains("torn segment"), "{stderr}");
    assert!(!stderr.contains("error"), "{stderr}");
    assert!(stdout.contains("log: /particles: 5 steps only in A, 6 to 10"), "{stdout}");
    assert!(stdout.contains("log: /particles: 5 common steps, bitwise equal"), "{stdout}");
}

#[test]
fn a_changed_collision_range_differs_first_at_step_one_on_the_first_squirmer() {
    let dir = scratch("collision");
    let contact = run(&dir, "contact", &[]);
    let apart = run(&dir, "apart", &["--set", "collision.range=1.0"]);
    let output = diff(&contact, &apart, &[]);
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(1), "{stdout}{}", text(&output.stderr));
    assert!(text(&output.stderr).is_empty(), "a difference is no error: {}", text(&output.stderr));
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines[0], "config: collision.range: 2.0 vs 1.0");
    assert!(lines.last().unwrap().starts_with("differ"), "{stdout}");
    // At the first step the pair is in contact with d_c = 2 cells only; the collision
    // sub-steps move body 0 (the lower id) at once, and position is its first quantity.
    let report = json(&diff(&contact, &apart, &["--json"]));
    assert_eq!(report["identical"], false);
    let first = &report["log"]["first"];
    assert_eq!(first["step"], 1, "{first}");
    assert_eq!(first["channel"], "/particles", "{first}");
    assert_eq!(first["body"], 0, "{first}");
    assert_eq!(first["quantity"], "position", "{first}");
    let quantities = |topic: &str| {
        report["log"]["channels"].as_array().unwrap().iter().find(|c| c["topic"] == topic).unwrap()["quantities"]
            .as_array()
            .unwrap()
            .clone()
    };
    let particles = quantities("/particles");
    let collision = particles.iter().find(|q| q["quantity"] == "force_collision").unwrap();
    assert_eq!(collision["first"]["step"], 1);
    assert_eq!(collision["first"]["b"], 0.0, "no collision force without contact");
    let diagnostics = quantities("/diagnostics");
    let contacts = diagnostics.iter().find(|q| q["quantity"] == "contacts").unwrap();
    assert_eq!((contacts["first"]["a"].clone(), contacts["first"]["b"].clone()), (1.0.into(), 0.0.into()));
}

#[test]
fn a_last_digit_change_of_re_is_within_1e_6_but_not_1e_15() {
    let dir = scratch("tolerance");
    let base = run(&dir, "base", &["--set", "fluid.re=1.0"]);
    let nudged = run(&dir, "nudged", &["--set", "fluid.re=1.000000000001"]);
    let output = diff(&base, &nudged, &["--tolerance", "1e-6"]);
    assert_identical(&output);
    assert!(text(&output.stdout).contains("config: fluid.re: 1.0 vs 1.000000000001 (within tolerance)"));
    let tight = diff(&base, &nudged, &["--tolerance", "1e-15", "--json"]);
    assert_eq!(tight.status.code(), Some(1), "{}", text(&tight.stdout));
    // Not only the key: the logged numbers themselves part by more than 1e-15 of their scale.
    assert!(json(&tight)["log"]["first"]["step"].as_u64().is_some(), "{}", text(&tight.stdout));
    assert_eq!(diff(&base, &nudged, &[]).status.code(), Some(1), "bitwise they differ");
}

#[test]
fn checkpoints_and_log_segments_compare_alone_and_a_corrupt_checkpoint_is_skipped() {
    let dir = scratch("parts");
    let a = run(&dir, "a", &[]);
    let b = run(&dir, "b", &[]);
    let c = run(&dir, "c", &["--set", "collision.range=1.0"]);
    let checkpoint = |run: &Path| run.join("checkpoints/step-00000010.ckpt");
    let segment = |run: &Path| run.join("log/segment-0000.mcap");
    assert_identical(&diff(&checkpoint(&a), &checkpoint(&b), &[]));
    assert_identical(&diff(&segment(&a), &segment(&b), &[]));
    let output = diff(&checkpoint(&a), &checkpoint(&c), &[]);
    assert_eq!(output.status.code(), Some(1));
    assert!(text(&output.stdout).contains("configuration hashes differ"), "{}", text(&output.stdout));
    assert_eq!(diff(&segment(&a), &segment(&c), &[]).status.code(), Some(1));

    // A damaged newest checkpoint in one run: named on stderr, the older common one compared.
    let damaged = checkpoint(&b);
    let mut bytes = std::fs::read(&damaged).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x10;
    std::fs::write(&damaged, &bytes).unwrap();
    let output = diff(&a, &b, &[]);
    assert_identical(&output);
    assert!(text(&output.stderr).starts_with("warning: skipping") && text(&output.stderr).contains("step-00000010"));
    assert!(text(&output.stdout).contains("checkpoint step 5:"), "{}", text(&output.stdout));
    // Compared alone, it is an error naming the file: exit 1, one line, no panic.
    let output = diff(&checkpoint(&a), &damaged, &[]);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("error: ") && stderr.contains("step-00000010.ckpt"), "{stderr}");
}

#[test]
fn bad_usage_is_one_error_line_and_exit_2() {
    let dir = scratch("usage");
    let a = run(&dir, "a", &[]);
    let missing = dir.join("missing");
    let notes = dir.join("notes.txt");
    std::fs::write(&notes, "hello").unwrap();
    let checkpoint = a.join("checkpoints/step-00000010.ckpt");
    let cases: [(Vec<&str>, &str); 6] = [
        (vec![a.to_str().unwrap(), missing.to_str().unwrap()], "missing"),
        (vec![a.to_str().unwrap(), checkpoint.to_str().unwrap()], "same kind"),
        (vec![notes.to_str().unwrap(), notes.to_str().unwrap()], "notes.txt"),
        (vec![dir.to_str().unwrap(), a.to_str().unwrap()], "run.toml"),
        (vec![a.to_str().unwrap(), a.to_str().unwrap(), "--tolerance", "-1"], "--tolerance"),
        (vec![a.to_str().unwrap(), a.to_str().unwrap(), "--tolerance", "tight"], "--tolerance"),
    ];
    for (args, needle) in cases {
        let mut full = vec!["diff"];
        full.extend(args);
        let output = squirm(&full);
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{full:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{full:?}: {stderr}");
        assert!(stderr.starts_with("error: ") && stderr.contains(needle), "{full:?}: {stderr}");
        assert!(output.stdout.is_empty(), "{full:?}");
    }
    let help = squirm(&["diff", "--help"]);
    assert!(help.status.success() && text(&help.stdout).contains("Usage"));
}
