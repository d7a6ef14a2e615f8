//! Running the real binary in temporary folders, and the contract's shape of an error.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A run small enough for the misuse tests: one squirmer on 16^3 cells, 20 steps, logging every
/// 2 and checkpointing every 10.
pub const TINY_RUN: &str = "\
[domain]
length = [8.0, 8.0, 8.0]
cells = [16, 16, 16]
boundary = [\"periodic\", \"periodic\", \"periodic\"]
[time]
dt = 0.01
steps = 20
[[squirmers.list]]
position = [4.0, 4.0, 4.0]
orientation = [0.0, 0.0, 1.0]
[forcing]
# a/dx 2: coarser than the implicit coupling's calibration (5-8), fine for the explicit
# scheme at this viscous number (0.04); the CLI's behaviour is the same in both.
coupling = \"explicit\"
[output]
log_every = 2
field_every = 10
checkpoint_every = 10
";

pub fn squirm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_squirm")).args(args).output().expect("run squirm")
}

/// An empty folder of its own for the test `name` of the test binary `suite`.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("squirm-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Exit `code` and exactly one `error:` line on stderr that mentions `needle`; any other line
/// is a `warning:` the run gave before it failed (a configuration outside the validated range).
pub fn assert_one_error(output: &Output, code: i32, needle: &str) {
    let text = stderr(output);
    assert_eq!(output.status.code(), Some(code), "stderr: {text}");
    let lines: Vec<&str> = text.lines().filter(|line| !line.starts_with("warning: ")).collect();
    assert_eq!(lines.len(), 1, "one line besides warnings expected: {text}");
    assert!(lines[0].starts_with("error: "), "{text}");
    assert!(lines[0].contains(needle), "`{needle}` not named: {text}");
    assert!(!text.contains("panicked") && !text.contains("internal error"), "{text}");
}

/// Exit code 2 and exactly one `error:` line that mentions `needle`.
pub fn assert_usage_error(output: &Output, needle: &str) {
    assert_one_error(output, 2, needle);
}

/// Every file under `dir`, by its path relative to `dir`, with its bytes, sorted: to show that a
/// command left a folder as it was.
pub fn files_under(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(folder) = pending.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else {
                files.push((path.strip_prefix(dir).unwrap().to_path_buf(), std::fs::read(&path).unwrap()));
            }
        }
    }
    files.sort();
    files
}
