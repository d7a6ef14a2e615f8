//! Fault tolerance on the real binary: a run killed with SIGKILL at several moments (with
//! checkpoints written every step, so some kills land inside a checkpoint or log write) and
//! resumed each time ends with the hash of the run that never stopped, its logs verify, and the
//! reader sees every logged step exactly once. SIGINT ends a run cleanly with a checkpoint and
//! exit code 130.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

use common::repo_path;

const CASE: &str = "runs/regression/monolayer_wedge.toml";
const STEPS: &str = "time.steps=240";

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_squirm"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("squirm-crash-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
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

#[test]
fn killed_runs_resume_to_the_uninterrupted_hash() {
    let straight = scratch("straight");
    finish(binary().args(run_args(&straight, &[])).output().unwrap());
    let expected = hash(&straight);

    let crashed = scratch("killed");
    let every_step = ["--set", "output.checkpoint_every=1", "--set", "output.keep_checkpoints=2"];
    let mut child = spawn(&run_args(&crashed, &every_step));
    std::thread::sleep(Duration::from_millis(400));
    child.kill().unwrap();
    child.wait().unwrap();
    for delay in [150, 300, 500] {
        if !crashed.join("checkpoints").exists() {
            break;
        }
        let mut child = spawn(&["resume".into(), crashed.to_string_lossy().into_owned(), "--quiet".into()]);
        std::thread::sleep(Duration::from_millis(delay));
        child.kill().unwrap();
        child.wait().unwrap();
    }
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
    let straight = scratch("sigint-straight");
    finish(binary().args(run_args(&straight, &[])).output().unwrap());
    let expected = hash(&straight);

    let interrupted = scratch("sigint");
    let child =
        binary().args(run_args(&interrupted, &[])).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    if output.status.code() == Some(0) {
        // The run finished before the signal arrived (a very fast machine): nothing to test.
        return;
    }
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("squirm resume"), "{stderr}");
    finish(binary().args(["verify", interrupted.to_str().unwrap()]).output().unwrap());
    finish(binary().args(["resume", interrupted.to_str().unwrap(), "--quiet"]).output().unwrap());
    assert_eq!(hash(&interrupted), expected);
    assert_eq!(logged_steps(&interrupted), expected_steps());
}
