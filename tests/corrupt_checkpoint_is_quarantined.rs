//! A checkpoint that fails its digests is renamed `*.ckpt.corrupt` by `resume` (kept byte for
//! byte for inspection, never listed or used again), and the run resumes from the previous good
//! checkpoint, ending bitwise equal to an uninterrupted run.
//!
//! Checked against a hand mutation (reverted): the quarantine in `newest_valid_checkpoint`
//! (src/cli/mod.rs) skipped, so the damaged file is only warned about: fails (no `.corrupt`).

mod common;

use common::cli::{squirm, stderr};

const TINY: &str = "\
[domain]
length = [8.0, 8.0, 8.0]
cells = [16, 16, 16]
boundary = [\"periodic\", \"periodic\", \"periodic\"]
[time]
dt = 0.01
steps = 30
[[squirmers.list]]
position = [4.0, 4.0, 4.0]
orientation = [0.0, 0.0, 1.0]
[output]
log_every = 5
field_every = 10
checkpoint_every = 10
keep_checkpoints = 5
";

fn succeeded(output: std::process::Output) -> std::process::Output {
    assert!(output.status.success(), "{}", stderr(&output));
    output
}

fn state_hash(run: &std::path::Path) -> String {
    String::from_utf8(succeeded(squirm(&["hash", run.to_str().unwrap()])).stdout).unwrap()
}

#[test]
fn resume_moves_a_damaged_checkpoint_aside_and_uses_the_previous_one() {
    let dir = common::Scratch::new("quarantine", "ckpt");
    std::fs::create_dir_all(&*dir).unwrap();
    let config = dir.join("tiny.toml");
    std::fs::write(&config, TINY).unwrap();
    let straight = dir.join("straight");
    succeeded(squirm(&["run", config.to_str().unwrap(), "--out", straight.to_str().unwrap(), "--quiet"]));

    let split = dir.join("split");
    let run = ["run", config.to_str().unwrap(), "--out", split.to_str().unwrap(), "--steps", "20", "--quiet"];
    succeeded(squirm(&run));
    let newest = split.join("checkpoints/step-00000020.ckpt");
    let mut damaged = std::fs::read(&newest).unwrap();
    let middle = damaged.len() / 2;
    damaged[middle] ^= 0x01;
    std::fs::write(&newest, &damaged).unwrap();

    // Resume from step 10 (the damaged 20 is skipped) for 20 more steps: the end of the straight run.
    let output = succeeded(squirm(&["resume", split.to_str().unwrap(), "--steps", "20", "--quiet"]));
    let aside = split.join("checkpoints/step-00000020.ckpt.corrupt");
    assert!(stderr(&output).contains(aside.to_str().unwrap()), "the move is reported: {}", stderr(&output));
    assert_eq!(std::fs::read(&aside).expect("the damaged checkpoint is kept aside"), damaged, "kept as it was");
    let log = squirm::log::read_run_log(&split).unwrap();
    let steps: Vec<u64> = log.diagnostics.iter().map(|d| d.step).collect();
    assert_eq!(steps, (1..=6).map(|k| 5 * k).collect::<Vec<_>>(), "resumed from step 10, each step logged once");
    assert_eq!(state_hash(&split), state_hash(&straight), "resumed from the previous good checkpoint");
    // The new checkpoint at step 20 is good; the quarantined file is not listed as a checkpoint.
    assert!(std::fs::read(&newest).unwrap() != damaged);
    succeeded(squirm(&["verify", split.to_str().unwrap()]));
    let info = succeeded(squirm(&["info", split.to_str().unwrap(), "--json"]));
    let listed: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    let text = listed["checkpoints"].to_string();
    assert!(!text.contains(".corrupt"), "{text}");

    // A second resume does not trip over the quarantined file.
    succeeded(squirm(&["resume", split.to_str().unwrap(), "--steps", "5", "--quiet"]));
    assert_eq!(std::fs::read(&aside).unwrap(), damaged);
}
