//! Issue 11, "clear messages": a full disk and a denied permission each stop the run with one
//! `error:` line that names the file and carries the OS error, exit 1.
//!
//! The full disk is a tiny tmpfs mounted in a private mount namespace (`unshare --mount`, with
//! `--user --map-root-user` when not root), so nothing outside the test sees it. Permissions
//! are denied by read-only folders; as root (which ignores them) the binary runs as `nobody`
//! through `setpriv`. Without `unshare` or `setpriv` the tests fail, they do not skip.
//!
//! Checked against a hand mutation (reverted): the log's I/O error printed with the file name
//! only, at the end (src/log/mod.rs `LogError::Io`): both tests fail.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Output};

use common::cli::{TINY_RUN, stderr};

const NOBODY: u32 = 65534;

/// Whether this test process runs as root (effective uid 0, from /proc/self/status).
fn running_as_root() -> bool {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let uids = status.lines().find(|line| line.starts_with("Uid:")).expect("a Uid line");
    uids.split_whitespace().nth(2) == Some("0")
}

/// Exit 1 and exactly one `error:` line naming `file` and `os_error`.
fn assert_named(output: &Output, file: &str, os_error: &str) {
    let text = stderr(output);
    assert_eq!(output.status.code(), Some(1), "{text}");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1, "one line expected: {text}");
    assert!(lines[0].starts_with("error: ") && lines[0].contains(file) && lines[0].contains(os_error), "{text}");
}

/// `squirm run` with its run folder on a tmpfs of `size` bytes.
fn run_on_a_full_disk(dir: &Path, size: &str) -> Output {
    let mount = dir.join("disk");
    std::fs::create_dir_all(&mount).unwrap();
    let config = dir.join("tiny.toml");
    std::fs::write(&config, TINY_RUN).unwrap();
    let script = format!(
        "mount -t tmpfs -o size={size} none '{}' && exec '{}' run '{}' --out '{}/run' --quiet",
        mount.display(),
        env!("CARGO_BIN_EXE_squirm"),
        config.display(),
        mount.display()
    );
    let mut command = Command::new("unshare");
    if !running_as_root() {
        command.args(["--user", "--map-root-user"]);
    }
    command.args(["--mount", "sh", "-c", &script]).output().expect("unshare (util-linux) runs")
}

#[test]
fn a_full_disk_names_the_file_and_the_os_error() {
    let dir = common::Scratch::new("full-disk", "log");
    std::fs::create_dir_all(&*dir).unwrap();
    // 16 kB fill up while the log is written; 128 kB hold the log (31 kB) but not the first
    // checkpoint (120 kB).
    let output = run_on_a_full_disk(&dir, "16k");
    assert_named(&output, "disk/run/log/segment-0000.mcap", "No space left on device (os error 28)");
    let output = run_on_a_full_disk(&dir, "128k");
    assert_named(&output, "disk/run/checkpoints/.step-00000010.ckpt.tmp", "No space left on device (os error 28)");
}

/// The binary, as `nobody` when the test runs as root.
fn unprivileged(args: &[&str]) -> Output {
    if running_as_root() {
        Command::new("setpriv")
            .args(["--reuid", &NOBODY.to_string(), "--regid", &NOBODY.to_string(), "--clear-groups"])
            .arg(env!("CARGO_BIN_EXE_squirm"))
            .args(args)
            .output()
            .expect("setpriv (util-linux) runs")
    } else {
        Command::new(env!("CARGO_BIN_EXE_squirm")).args(args).output().unwrap()
    }
}

fn set_mode(path: &Path, mode: u32) {
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

#[test]
fn a_denied_permission_names_the_file_and_the_os_error() {
    let dir = common::Scratch::new("permission", "denied");
    std::fs::create_dir_all(&*dir).unwrap();
    let config = dir.join("tiny.toml");
    std::fs::write(&config, TINY_RUN).unwrap();
    if running_as_root() {
        std::os::unix::fs::chown(&*dir, Some(NOBODY), Some(NOBODY)).unwrap();
        std::os::unix::fs::chown(&config, Some(NOBODY), Some(NOBODY)).unwrap();
    }
    let (config, run) = (config.to_str().unwrap().to_string(), dir.join("run"));
    let out = run.to_str().unwrap();
    let output = unprivileged(&["run", &config, "--out", out, "--steps", "10", "--quiet"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let denied = "Permission denied (os error 13)";

    // The checkpoint folder is read-only: the next checkpoint cannot be written.
    set_mode(&run.join("checkpoints"), 0o555);
    let output = unprivileged(&["resume", out, "--steps", "10", "--quiet"]);
    assert_named(&output, "run/checkpoints/.step-00000020.ckpt.tmp", denied);
    set_mode(&run.join("checkpoints"), 0o755);

    // The log folder is read-only: the resumed run's segment cannot be created.
    set_mode(&run.join("log"), 0o555);
    let output = unprivileged(&["resume", out, "--steps", "10", "--quiet"]);
    assert_named(&output, "run/log/segment-", denied);
    assert!(stderr(&output).contains("cannot create the log segment"), "{}", stderr(&output));
    set_mode(&run.join("log"), 0o755);

    // A checkpoint that cannot be read is named, and kept (only a failed digest quarantines).
    let checkpoint = run.join("checkpoints/step-00000010.ckpt");
    set_mode(&checkpoint, 0o000);
    let output = unprivileged(&["resume", out, "--steps", "10", "--quiet"]);
    assert_named(&output, "run/checkpoints/step-00000010.ckpt", denied);
    set_mode(&checkpoint, 0o644);
    assert!(checkpoint.exists() && !run.join("checkpoints/step-00000010.ckpt.corrupt").exists());

    // The run folder's parent is read-only: the folder cannot be made.
    set_mode(&dir, 0o555);
    let other = dir.join("other");
    let output = unprivileged(&["run", &config, "--out", other.to_str().unwrap(), "--quiet"]);
    set_mode(&dir, 0o755);
    assert_named(&output, "other", denied);
}
