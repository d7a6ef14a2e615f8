//! Fault tolerance on the real binary: a run killed with SIGKILL at several moments (with
//! checkpoints written every step, so some kills land inside a checkpoint or log write) and
//! resumed each time ends with the hash of the run that never stopped, its logs verify, and the
//! reader sees every logged step exactly once. SIGINT and SIGTERM end a run cleanly with a
//! checkpoint and exit code 130.
//!
//! Every kill waits for an observable event, not a fixed time: a new checkpoint file (a step
//! past the previous trial's newest) for SIGKILL, the first scheduled checkpoint for SIGINT/SIGTERM (by
//! then the handler is installed: it is set before the run loop starts). Each trial asserts
//! that the process was still running when signalled and that the signal, not the end of the
//! run, ended it. Timeouts are generous (120 s) so a slow machine waits instead of failing.
//!
//! A trial that cannot interrupt a running process (a run too short to reach the event, or
//! one that ends before the signal) now fails, naming why, instead of passing vacuously as the
//! old SIGINT test did when the run finished first.

mod common;

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

use common::{Scratch, repo_path, wait_for};

const CASE: &str = "runs/regression/monolayer_wedge.toml";
const STEPS: &str = "time.steps=240";
const TIMEOUT: Duration = Duration::from_secs(120);

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_squirm"))
}

fn scratch(name: &str) -> Scratch {
    Scratch::new("crash", name)
}

fn finish(output: Output) -> Output {
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    output
}

fn run_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut args = vec![
        "run".to_string(),
        repo_path(CASE).to_string_lossy().into_owned(),
        "--out".into(),
        out.to_string_lossy().into_owned(),
        "--quiet".into(),
        "--set".into(),
        STEPS.into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

fn hash(dir: &Path) -> String {
    let output = finish(binary().args(["hash", dir.to_str().unwrap()]).output().unwrap());
    String::from_utf8(output.stdout).unwrap()
}

fn spawn(args: &[String]) -> Child {
    binary().args(args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap()
}

fn logged_steps(dir: &Path) -> Vec<u64> {
    squirm::log::read_run_log(dir).unwrap().diagnostics.iter().map(|d| d.step).collect()
}

fn expected_steps() -> Vec<u64> {
    (1..=48).map(|n| n * 5).collect()
}

/// Step of the newest complete checkpoint file (`step-NNNNNNNN.ckpt`; temporary files of an
/// atomic write in progress are not counted).
fn newest_checkpoint(dir: &Path) -> Option<u64> {
    std::fs::read_dir(dir.join("checkpoints"))
        .ok()?
        .filter_map(|entry| {
            let name = entry.ok()?.file_name().to_string_lossy().into_owned();
            name.strip_prefix("step-")?.strip_suffix(".ckpt")?.parse().ok()
        })
        .max()
}

/// Wait until `dir` holds a checkpoint past `after`, then SIGKILL `child`, asserting that it was
/// still running and that the kill ended it. Returns the newest checkpoint seen before the kill.
fn kill_after_checkpoint(mut child: Child, dir: &Path, after: Option<u64>) -> u64 {
    wait_for("a checkpoint", TIMEOUT, || {
        assert!(child.try_wait().unwrap().is_none(), "the run had already ended before a new checkpoint");
        newest_checkpoint(dir) > after
    });
    let seen = newest_checkpoint(dir).unwrap();
    assert!(child.try_wait().unwrap().is_none(), "the run had already ended: nothing to interrupt");
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9), "the kill, not the end of the run, must stop it ({status})");
    seen
}

#[test]
fn killed_runs_resume_to_the_uninterrupted_hash() {
    let straight = scratch("straight");
    finish(binary().args(run_args(&straight, &[])).output().unwrap());
    let expected = hash(&straight);

    let crashed = scratch("killed");
    let every_step = ["--set", "output.checkpoint_every=1", "--set", "output.keep_checkpoints=2"];
    let mut seen = kill_after_checkpoint(spawn(&run_args(&crashed, &every_step)), &crashed, None);
    for _ in 0..3 {
        let resumed = spawn(&["resume".into(), crashed.to_string_lossy().into_owned(), "--quiet".into()]);
        seen = kill_after_checkpoint(resumed, &crashed, Some(seen));
    }
    assert!(seen < 240, "the kills must land mid-run (last checkpoint seen {seen})");
    finish(binary().args(["resume", crashed.to_str().unwrap(), "--quiet"]).output().unwrap());
    // The crashed run checkpointed every step: its configuration hash differs, its state hash
    // may not.
    assert_eq!(hash(&crashed), expected);
    finish(binary().args(["verify", crashed.to_str().unwrap()]).output().unwrap());
    assert_eq!(logged_steps(&crashed), expected_steps());
    let segments = squirm::log::segment_paths(&crashed).unwrap().len();
    assert!(segments >= 3, "the kills must land mid-run ({segments} segments)");
}

#[test]
fn sigint_writes_a_checkpoint_and_exits_130() {
    interrupted_run_resumes_to_the_straight_hash("INT");
}

#[test]
fn sigterm_writes_a_checkpoint_and_exits_130() {
    interrupted_run_resumes_to_the_straight_hash("TERM");
}

fn interrupted_run_resumes_to_the_straight_hash(signal: &str) {
    let straight = scratch(&format!("{signal}-straight"));
    finish(binary().args(run_args(&straight, &[])).output().unwrap());
    let expected = hash(&straight);

    let interrupted = scratch(signal);
    let mut child =
        binary().args(run_args(&interrupted, &[])).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    // The case checkpoints every 10 steps; the first one means the run loop (and the handler) is
    // running.
    wait_for("the first checkpoint", TIMEOUT, || {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before its first checkpoint");
        newest_checkpoint(&interrupted).is_some()
    });
    assert!(child.try_wait().unwrap().is_none(), "the run had already ended: nothing to interrupt");
    let status = Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "the interrupt must end the run: {stderr}");
    assert!(stderr.contains("squirm resume"), "{stderr}");
    let stopped_at = newest_checkpoint(&interrupted).unwrap();
    assert!(stopped_at < 240, "checkpoint of the interrupted step {stopped_at}");
    finish(binary().args(["verify", interrupted.to_str().unwrap()]).output().unwrap());
    finish(binary().args(["resume", interrupted.to_str().unwrap(), "--quiet"]).output().unwrap());
    assert_eq!(hash(&interrupted), expected);
    assert_eq!(logged_steps(&interrupted), expected_steps());
}
