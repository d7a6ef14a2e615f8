//! The contract's command-line behaviour, on the real binary in temporary folders: exit codes,
//! one-line errors naming the key, run folders never overwritten without --force, hash format,
//! verify, resume bitwise equal to a straight run, corrupt checkpoints skipped, and --help.

mod common;

use std::path::Path;

use common::cli::{assert_usage_error, squirm, stderr};
use common::repo_path;

/// An empty scratch folder, removed when the test ends.
fn scratch(name: &str) -> common::Scratch {
    let dir = common::Scratch::new("cli", name);
    std::fs::create_dir_all(&*dir).unwrap();
    dir
}

const SMALL: &str = "runs/regression/monolayer_wedge.toml";

fn write_config(dir: &Path, text: &str) -> String {
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn bad_configurations_are_refused_with_the_key_named() {
    let dir = scratch("bad");
    let cases: [(&str, &str); 7] = [
        ("[fluid]\nreynolds = 1.0\n", "reynolds"),
        ("[fluid]\nre = nan\n", "fluid.re"),
        ("[fluid]\nre = -1.0\n", "fluid.re"),
        ("[domain]\nlength = [8.0, 8.0, 8.0]\ncells = [32, 32, 16]\n", "domain.cells"),
        ("[domain]\nboundary = [\"periodic\", \"periodic\", \"slippery\"]\n", "slippery"),
        ("[domain]\ncells = [0, 32, 32]\n", "domain.cells[0]"),
        ("[time]\ndt = 0.0\n", "time.dt"),
    ];
    for (index, (text, needle)) in cases.iter().enumerate() {
        let out = dir.join(format!("run{index}"));
        let config = write_config(&dir, text);
        let output = squirm(&["run", &config, "--out", out.to_str().unwrap(), "--quiet"]);
        assert_usage_error(&output, needle);
        assert!(!out.join("run.toml").exists(), "nothing may be written for a bad configuration");
    }
    // Bad geometry: an obstacle thinner than a cell, a squirmer overlapping an obstacle, an
    // obstacle outside the box, an impossible random placement.
    let geometry: [(&str, &str); 5] = [
        (
            "[domain]\nlength = [16.0, 16.0, 4.0]\ncells = [32, 32, 8]\n[[obstacles]]\nshape = \"wedge\"\ncenter = [8.0, 8.0, 2.0]\narm_length = 1.5\n",
            "obstacles[0].arm_length",
        ),
        (
            "[domain]\nlength = [16.0, 16.0, 4.0]\ncells = [32, 32, 8]\n[[obstacles]]\nshape = \"wedge\"\ncenter = [8.0, 8.0, 2.0]\nthickness = 0.2\n",
            "obstacles[0].thickness",
        ),
        (
            "[domain]\nlength = [16.0, 16.0, 4.0]\ncells = [32, 32, 8]\n[[squirmers.list]]\nposition = [8.5, 8.0, 2.0]\norientation = [1.0, 0.0, 0.0]\n[[obstacles]]\nshape = \"cylinder\"\ncenter = [8.0, 8.0, 2.0]\n",
            "squirmers.list[0].position",
        ),
        (
            "[domain]\nlength = [16.0, 16.0, 4.0]\ncells = [32, 32, 8]\n[[obstacles]]\nshape = \"sphere\"\ncenter = [18.0, 8.0, 2.0]\n",
            "obstacles[0].center[0]",
        ),
        (
            "[domain]\nlength = [8.0, 8.0, 4.0]\ncells = [32, 32, 16]\n[squirmers]\nconfine = \"monolayer\"\n[squirmers.random]\ncount = 40\n",
            "squirmers.random",
        ),
    ];
    for (index, (text, needle)) in geometry.iter().enumerate() {
        let out = dir.join(format!("geometry{index}"));
        let config = write_config(&dir, text);
        let output = squirm(&["run", &config, "--out", out.to_str().unwrap(), "--quiet"]);
        assert_usage_error(&output, needle);
        assert!(!out.join("run.toml").exists(), "nothing may be written for bad geometry");
    }
    let out = dir.join("set");
    let output = squirm(&["run", "--out", out.to_str().unwrap(), "--set", "time.dt=-1", "--quiet"]);
    assert_usage_error(&output, "time.dt");
    // The largest grid validation allows (2^31 cells, 2048 x 1024 x 1024: about 515 GB at the
    // 240 bytes a cell that the check assumes) is refused before anything is allocated on any
    // machine with less memory than that. The old 4096 x 4096 x 64 grid (258 GB) was not refused
    // on a larger node; on a machine with more than 515 GB no valid grid can reach the memory
    // check, so this part is skipped there, saying so.
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
        line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kib| kib * 1024)
    });
    match total {
        Some(total) if total < (1u64 << 31) * 240 => {
            let config = write_config(&dir, "[domain]\nlength = [128.0, 64.0, 64.0]\ncells = [2048, 1024, 1024]\n");
            let output = squirm(&["run", &config, "--out", out.to_str().unwrap(), "--quiet"]);
            assert_usage_error(&output, "GB");
        }
        _ => eprintln!("memory refusal not checked: this machine holds the largest valid grid ({total:?} bytes)"),
    }
    let output = squirm(&["run", "--out", out.to_str().unwrap(), "--set", "collision.stifness=3", "--quiet"]);
    assert_usage_error(&output, "stifness");
    let output = squirm(&["run", dir.join("missing.toml").to_str().unwrap(), "--quiet"]);
    assert_usage_error(&output, "missing.toml");
}

#[test]
fn an_existing_run_is_kept_unless_forced() {
    let dir = scratch("force");
    let out = dir.join("run");
    let case = repo_path(SMALL);
    let first = squirm(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--steps", "2", "--quiet"]);
    assert!(first.status.success(), "{}", stderr(&first));
    let before = std::fs::read(out.join("run.toml")).unwrap();
    let again = squirm(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--steps", "3", "--quiet"]);
    assert_usage_error(&again, "--force");
    assert_eq!(std::fs::read(out.join("run.toml")).unwrap(), before);
    let forced =
        squirm(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--steps", "3", "--force", "--quiet"]);
    assert!(forced.status.success(), "{}", stderr(&forced));
}

fn hash_line(path: &Path) -> String {
    let output = squirm(&["hash", path.to_str().unwrap()]);
    assert!(output.status.success(), "{}", stderr(&output));
    let line = String::from_utf8(output.stdout).unwrap().trim().to_string();
    let fields: Vec<&str> = line.split(' ').collect();
    assert_eq!(fields.len(), 3, "{line}");
    assert!(fields[0].len() == 64 && fields[0].chars().all(|c| c.is_ascii_hexdigit()), "{line}");
    assert!(fields[1].starts_with("step=") && fields[2].starts_with("t="), "{line}");
    line
}

#[test]
fn resume_is_bitwise_equal_to_a_straight_run_and_corrupt_checkpoints_are_skipped() {
    let dir = scratch("resume");
    let case = repo_path(SMALL);
    let straight = dir.join("straight");
    let output = squirm(&["run", case.to_str().unwrap(), "--out", straight.to_str().unwrap(), "--quiet"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let expected = hash_line(&straight);

    let split = dir.join("split");
    let output = squirm(&["run", case.to_str().unwrap(), "--out", split.to_str().unwrap(), "--steps", "12", "--quiet"]);
    assert!(output.status.success(), "{}", stderr(&output));
    // Checkpoints at 10 and 12; damage the newest: resume must skip it, name it, and still end
    // bitwise equal from step 10.
    let newest = split.join("checkpoints/step-00000012.ckpt");
    let mut bytes = std::fs::read(&newest).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x40;
    std::fs::write(&newest, &bytes).unwrap();
    let verify = squirm(&["verify", split.to_str().unwrap()]);
    assert_eq!(verify.status.code(), Some(1));
    assert!(stderr(&verify).contains("step-00000012.ckpt"), "{}", stderr(&verify));

    // `--steps 12` made 12 the configured end; resume from 10 adds the remaining 10 steps.
    let output = squirm(&["resume", split.to_str().unwrap(), "--steps", "10", "--quiet"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(stderr(&output).contains("step-00000012.ckpt"), "the skipped checkpoint is named");
    assert_eq!(hash_line(&split), expected);
    let verify = squirm(&["verify", split.to_str().unwrap()]);
    assert!(verify.status.success(), "{}", stderr(&verify));

    // The log seen by the reader holds every logged step once.
    let log = squirm::log::read_run_log(&split).unwrap();
    let steps: Vec<u64> = log.diagnostics.iter().map(|d| d.step).collect();
    assert_eq!(steps, vec![5, 10, 15, 20]);

    let info = squirm(&["info", split.to_str().unwrap(), "--json"]);
    assert!(info.status.success());
    let parsed: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    assert!(parsed["checkpoints"].as_array().is_some_and(|c| !c.is_empty()));
}

#[test]
fn replay_writes_statistics_from_the_logs_alone() {
    let dir = scratch("replay");
    let case = repo_path(SMALL);
    let run = dir.join("run");
    let output = squirm(&["run", case.to_str().unwrap(), "--out", run.to_str().unwrap(), "--quiet"]);
    assert!(output.status.success(), "{}", stderr(&output));
    std::fs::remove_dir_all(run.join("checkpoints")).unwrap();
    let output = squirm(&["replay", run.to_str().unwrap(), "--quiet"]);
    assert!(output.status.success(), "{}", stderr(&output));
    for name in ["summary.json", "trajectory.csv", "msd.csv", "p_theta.png", "density.csv", "g_r.csv"] {
        assert!(run.join("stats").join(name).exists(), "{name} missing");
    }
    let first = std::fs::read(run.join("stats/msd.csv")).unwrap();
    let output = squirm(&["replay", run.to_str().unwrap(), "--quiet"]);
    assert!(output.status.success());
    assert_eq!(std::fs::read(run.join("stats/msd.csv")).unwrap(), first, "replay is byte-identical");
    let output = squirm(&["replay", run.to_str().unwrap(), "--stats", "g_r,nonsense", "--quiet"]);
    assert_usage_error(&output, "nonsense");
}

#[test]
fn every_command_has_help() {
    for command in [
        &["--help"][..],
        &["run", "--help"],
        &["resume", "--help"],
        &["verify", "--help"],
        &["hash", "--help"],
        &["replay", "--help"],
        &["info", "--help"],
    ] {
        let output = squirm(command);
        assert!(output.status.success(), "{command:?}");
        assert!(String::from_utf8_lossy(&output.stdout).contains("Usage"), "{command:?}");
    }
    let output = squirm(&["frobnicate"]);
    assert_eq!(output.status.code(), Some(2));
}

#[test]
fn checking_missing_or_foreign_files_fails_cleanly() {
    let dir = scratch("foreign");
    let foreign = dir.join("notes.ckpt");
    std::fs::write(&foreign, b"hello").unwrap();
    for args in [&["verify", foreign.to_str().unwrap()][..], &["hash", foreign.to_str().unwrap()]] {
        let output = squirm(args);
        assert_eq!(output.status.code(), Some(1), "{args:?}");
        assert!(stderr(&output).starts_with("error: ") && !stderr(&output).contains("panicked"));
    }
    let output = squirm(&["resume", dir.join("nothing").to_str().unwrap(), "--quiet"]);
    assert_eq!(output.status.code(), Some(2));
}

#[test]
fn a_blow_up_stops_the_run_naming_the_step_and_keeps_the_log() {
    let dir = scratch("blowup");
    let out = dir.join("run");
    let output = squirm(&[
        "run",
        repo_path("runs/regression/taylor_green_periodic.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "time.dt=0.3",
        "--set",
        "output.log_every=1",
        "--quiet",
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{text}");
    assert!(text.starts_with("error: ") && text.contains("step 1") && text.contains("CFL"), "{text}");
    assert_eq!(text.lines().count(), 1, "{text}");
    // What was written before the blow-up is intact and readable.
    assert!(out.join("run.toml").exists());
    squirm::log::read_run_log(&out).expect("the log stays readable");
}

/// `--threads 0` is a usage error naming the flag (rayon would read 0 as "all cores", silently
/// ignoring the request), for `run` and `resume` alike; `--threads 1` and `--threads 2` give the
/// same hash (the contract: the thread count never changes a result). Checked against a hand
/// mutation (reverted): the `threads == 0` check removed from `set_threads` in src/cli/mod.rs,
/// the run starts and the test fails on the exit code.
#[test]
fn threads_zero_is_refused_and_thread_counts_agree() {
    let dir = scratch("threads");
    let mut hashes = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("run{threads}"));
        let output = squirm(&[
            "run",
            repo_path(SMALL).to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--steps",
            "10",
            "--quiet",
        ]);
        assert!(output.status.success(), "{}", stderr(&output));
        hashes.push(hash_line(&out));
    }
    assert_eq!(hashes[0], hashes[1], "--threads 1 and 2 differ");
    let out = dir.join("zero");
    let output = squirm(&[
        "run",
        repo_path(SMALL).to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "0",
        "--quiet",
    ]);
    assert_usage_error(&output, "--threads");
    assert!(!out.join("run.toml").exists(), "nothing may be written");
    let resumed = dir.join("run1");
    let output = squirm(&["resume", resumed.to_str().unwrap(), "--threads", "0", "--quiet"]);
    assert_usage_error(&output, "--threads");
}

/// `resume` refuses a run whose `run.toml` was edited after its checkpoints were written (the
/// checkpoint records the configuration hash), naming run.toml, and leaves the run untouched.
/// Checked against a hand mutation (reverted): the config-hash comparison in `resume` of
/// src/cli/mod.rs disabled (`if false && ...`), the resume runs on, and the test fails.
#[test]
fn resume_refuses_an_edited_run_toml() {
    let dir = scratch("edited");
    let out = dir.join("run");
    let output = squirm(&[
        "run",
        repo_path(SMALL).to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--steps",
        "10",
        "--quiet",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let run_toml = out.join("run.toml");
    let text = std::fs::read_to_string(&run_toml).unwrap();
    let edited = text.replacen("re = 0.5", "re = 0.25", 1);
    assert_ne!(edited, text, "the edit must change run.toml");
    std::fs::write(&run_toml, &edited).unwrap();
    let before = hash_line(&out);
    let output = squirm(&["resume", out.to_str().unwrap(), "--steps", "10", "--quiet"]);
    assert_usage_error(&output, "run.toml");
    assert!(stderr(&output).contains("edited"), "{}", stderr(&output));
    assert_eq!(hash_line(&out), before, "the refused resume must not advance the run");
}

/// A run outside the range where its coupling was validated starts (it is the user's choice),
/// with one `warning:` line that names the key and the way back; inside the range, none.
#[test]
fn runs_outside_the_validated_range_are_warned_about() {
    let dir = scratch("validity");
    let config = write_config(&dir, common::cli::TINY_RUN);
    let run = |name: &str, sets: &[&str]| {
        let out = dir.join(name);
        let mut args = vec!["run", config.as_str(), "--out", out.to_str().unwrap(), "--quiet", "--steps", "1"];
        for set in sets {
            args.extend(["--set", set]);
        }
        let output = squirm(&args);
        assert!(output.status.success(), "{name}: {}", stderr(&output));
        stderr(&output).lines().filter(|line| line.starts_with("warning: ")).map(str::to_owned).collect::<Vec<_>>()
    };
    // TINY_RUN: dx 0.5, Re 1, dt 0.01: viscous number 0.04 (4 at Re 0.01).
    assert!(run("inside", &[]).is_empty());
    let slow = run("explicit_large_viscous_number", &["fluid.re=0.01"]);
    assert_eq!(slow.len(), 1, "{slow:?}");
    assert!(slow[0].contains("viscous number") && slow[0].contains("forcing.coupling = \"implicit\""), "{}", slow[0]);
    let coarse = run("implicit_coarse", &["forcing.coupling=\"implicit\""]);
    assert_eq!(coarse.len(), 1, "{coarse:?}");
    assert!(coarse[0].contains("squirmers.radius / dx is 2"), "{}", coarse[0]);
    let implicit = [
        "forcing.coupling=\"implicit\"",
        "fluid.re=0.01",
        "squirmers.radius=2.5",
        "squirmers.list.0.position=[4.0,4.0,4.0]",
    ];
    assert!(run("implicit_large_viscous_number", &implicit).is_empty());
}
