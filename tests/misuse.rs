//! Issue 11, "no run folder ever loses data silently": the binary used as a hostile user would,
//! one regression test per case of the issue, named for the bug it pins. Every case runs on a
//! 16^3 periodic box with one squirmer (a few hundredths of a second per run).

mod common;
mod log_support;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::cli::{TINY_RUN, assert_one_error, assert_usage_error, files_under, squirm, stderr};

/// A scratch folder holding `tiny.toml`; returns (folder, config path).
fn setup(name: &str) -> (PathBuf, String) {
    let dir = common::cli::scratch("misuse", name);
    let config = dir.join("tiny.toml");
    std::fs::write(&config, TINY_RUN).unwrap();
    (dir, config.to_string_lossy().into_owned())
}

fn run(config: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["run", config, "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    squirm(&args)
}

fn succeeded(output: std::process::Output) -> std::process::Output {
    assert!(output.status.success(), "{}", stderr(&output));
    output
}

/// Every file under `dir` with its bytes, the lock file aside (it names the last holder).
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    files_under(dir).into_iter().filter(|(path, _)| path.file_name().unwrap() != "squirm.lock").collect()
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_squirm")).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap()
}

fn interrupt(child: &Child) {
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
}

/// Wait until `dir`'s lock file names `pid` (the run holds the folder).
fn wait_for_lock(dir: &Path, pid: u32) {
    let deadline = Instant::now() + Duration::from_secs(20);
    while std::fs::read_to_string(dir.join("squirm.lock")).ok().and_then(|t| t.trim().parse().ok()) != Some(pid) {
        assert!(Instant::now() < deadline, "the run never took its lock");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn force_with_a_failing_configuration_keeps_the_old_run() {
    let (dir, config) = setup("force");
    let out = dir.join("run");
    succeeded(run(&config, &out, &[]));
    let before = snapshot(&out);
    // An impossible placement, a grid beyond memory, an obstacle wider than the box: each used
    // to be found only after the old run was deleted.
    for bad in [
        "squirmers.random.count=1000",
        "domain.cells=[4096,4096,4096]",
        "obstacles=[{shape=\"sphere\",center=[4.0,4.0,4.0],radius=3.9}]",
    ] {
        let output = run(&config, &out, &["--force", "--set", bad]);
        assert_eq!(output.status.code(), Some(2), "{bad}: {}", stderr(&output));
        assert_eq!(snapshot(&out), before, "{bad}: the old run must be untouched");
    }
    // A forced run that starts replaces the old one, and keeps nothing of it once it has a
    // checkpoint.
    succeeded(run(&config, &out, &["--force", "--steps", "10"]));
    assert!(!out.join("replaced-run").exists());
    assert!(out.join("checkpoints/step-00000010.ckpt").exists());
    assert!(!out.join("checkpoints/step-00000020.ckpt").exists(), "the old run's checkpoints are gone");
}

#[test]
fn force_keeps_the_old_run_aside_until_the_new_run_has_a_checkpoint() {
    let (dir, config) = setup("force-aside");
    let out = dir.join("run");
    succeeded(run(&config, &out, &[]));
    let before = snapshot(&out);
    // The new run blows up at its first step, before any checkpoint: the old run is kept whole.
    let blow_up = ["--force", "--set", "fluid.initial=\"taylor-green\"", "--set", "time.dt=0.5"];
    let output = run(&config, &out, &blow_up);
    assert_one_error(&output, 1, "replaced-run");
    assert_eq!(snapshot(&out.join("replaced-run")), before);
    // A second --force does not guess which of the two runs is wanted.
    assert_usage_error(&run(&config, &out, &["--force"]), "replaced-run");
    assert_eq!(snapshot(&out.join("replaced-run")), before);
}

#[test]
fn a_second_process_on_a_run_folder_in_use_is_refused() {
    let (dir, config) = setup("lock");
    let out = dir.join("run");
    succeeded(run(&config, &out, &["--steps", "10"]));
    let child = spawn(&["resume", out.to_str().unwrap(), "--steps", "100000000", "--quiet"]);
    wait_for_lock(&out, child.id());
    let pid = child.id().to_string();
    let started = Instant::now();
    assert_usage_error(&squirm(&["resume", out.to_str().unwrap(), "--steps", "10", "--quiet"]), &pid);
    assert_usage_error(&run(&config, &out, &["--force"]), &pid);
    assert!(started.elapsed() < Duration::from_secs(5), "refused at once, not after waiting");
    // verify says the run is in progress instead of suggesting a resume of a torn segment.
    let verify = squirm(&["verify", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&verify.stdout);
    assert!(verify.status.success(), "{}{text}", stderr(&verify));
    assert!(text.contains("in progress") && text.contains(&pid), "{text}");
    interrupt(&child);
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(130), "{}", stderr(&output));
    // The holder has gone: the folder is free again, and the log of both segments is whole.
    succeeded(squirm(&["resume", out.to_str().unwrap(), "--steps", "2", "--quiet"]));
    succeeded(squirm(&["verify", out.to_str().unwrap()]));
}

#[test]
fn a_killed_holder_does_not_block_its_run_folder() {
    let (dir, config) = setup("lock-killed");
    let out = dir.join("run");
    succeeded(run(&config, &out, &["--steps", "10"]));
    let mut child = spawn(&["resume", out.to_str().unwrap(), "--steps", "100000000", "--quiet"]);
    wait_for_lock(&out, child.id());
    child.kill().unwrap();
    child.wait().unwrap();
    succeeded(squirm(&["resume", out.to_str().unwrap(), "--steps", "2", "--quiet"]));
}

/// `run` of the tiny case with `--set` overrides must fail at once: exit 2, one `error:` line
/// naming `needle`.
fn assert_refused_at_once(dir: &Path, config: &str, overrides: &[&str], needle: &str) {
    let mut args = Vec::new();
    for set in overrides {
        args.extend(["--set", set]);
    }
    let started = Instant::now();
    let output = run(config, &dir.join("refused"), &args);
    assert_usage_error(&output, needle);
    assert!(started.elapsed() < Duration::from_secs(3), "{overrides:?} took {:?}", started.elapsed());
    assert!(!dir.join("refused/run.toml").exists(), "{overrides:?}: nothing may be written");
}

#[test]
fn absurd_values_that_panicked_are_refused() {
    let (dir, config) = setup("panics");
    assert_refused_at_once(&dir, &config, &["squirmers.radius=1e300"], "squirmers.radius");
    let count = ["squirmers.list=[]", "squirmers.random.count=9223372036854775807"];
    assert_refused_at_once(&dir, &config, &count, "squirmers.random");
}

/// Points 1.2 dx apart (the explicit scheme's default) made the implicit coupling diverge
/// (docs/validation.md); the explicit scheme still takes them.
#[test]
fn an_implicit_coupling_with_points_too_close_is_refused() {
    let (dir, config) = setup("close_points");
    let close = ["forcing.coupling=\"implicit\"", "forcing.point_spacing=1.2"];
    assert_refused_at_once(&dir, &config, &close, "forcing.point_spacing");
    succeeded(run(
        &config,
        &dir.join("explicit"),
        &["--set", "forcing.coupling=\"explicit\"", "--set", "forcing.point_spacing=1.2", "--steps", "1"],
    ));
}

#[test]
fn absurd_sizes_that_aborted_on_allocation_are_refused() {
    let (dir, config) = setup("aborts");
    let huge_sphere = "obstacles=[{shape=\"sphere\",center=[4.0,4.0,4.0],radius=1e6}]";
    assert_refused_at_once(&dir, &config, &["squirmers.list=[]", huge_sphere], "obstacles[0]");
    let count = ["squirmers.list=[]", "squirmers.random.count=1000000000000"];
    assert_refused_at_once(&dir, &config, &count, "squirmers.random");
    // A body wider than the periodic box overlaps its own image.
    let wide_cylinder = "obstacles=[{shape=\"cylinder\",center=[4.0,4.0,4.0],radius=4.5,height=2.0}]";
    assert_refused_at_once(&dir, &config, &["squirmers.list=[]", wide_cylinder], "periodic image");

    // A sparse segment whose first record claims 64 GB: the reader bounds record sizes.
    let out = dir.join("run");
    succeeded(run(&config, &out, &[]));
    let segment = out.join("log/segment-0000.mcap");
    let mut forged = b"\x89MCAP0\r\n\x01".to_vec();
    forged.extend_from_slice(&64_000_000_000u64.to_le_bytes());
    std::fs::write(&segment, &forged).unwrap();
    std::fs::OpenOptions::new().write(true).open(&segment).unwrap().set_len(64_000_000_100).unwrap();
    let started = Instant::now();
    let output = squirm(&["verify", segment.to_str().unwrap()]);
    assert_one_error(&output, 1, "segment-0000.mcap");
    assert!(started.elapsed() < Duration::from_secs(3));
    // `info` describes a segment without summary as torn (what it can recover: nothing here)
    // and names the impossible record, at once.
    let started = Instant::now();
    let output = squirm(&["info", segment.to_str().unwrap()]);
    let described = String::from_utf8_lossy(&output.stdout).into_owned();
    assert_eq!(output.status.code(), Some(0), "{described}{}", stderr(&output));
    assert!(described.contains("torn") && described.contains("claims 64000000000 bytes"), "{described}");
    assert!(started.elapsed() < Duration::from_secs(3));
    let output = squirm(&["replay", out.to_str().unwrap(), "--quiet"]);
    assert!(matches!(output.status.code(), Some(0 | 1)), "{}", stderr(&output));
    assert!(stderr(&output).contains("claims 64000000000 bytes"), "{}", stderr(&output));
}

#[test]
fn absurd_requests_that_hung_are_refused_at_once() {
    let (dir, config) = setup("hangs");
    let crowd = ["squirmers.list=[]", "squirmers.random.count=1000000"];
    assert_refused_at_once(&dir, &config, &crowd, "densest packing");
    assert_refused_at_once(&dir, &config, &["time.collision_substeps=4000000000"], "time.collision_substeps");
    let mut planes = String::from(TINY_RUN);
    for index in 0..50_000 {
        planes.push_str(&format!("[[output.planes]]\nname = \"p{index}\"\nnormal = \"z\"\ncoordinate = 4.0\n"));
    }
    let many = dir.join("planes.toml");
    std::fs::write(&many, planes).unwrap();
    assert_refused_at_once(&dir, many.to_str().unwrap(), &[], "output.planes");
}

#[test]
fn a_squirmer_list_beside_a_random_placement_is_refused_not_ignored() {
    let (dir, config) = setup("list-and-random");
    assert_refused_at_once(&dir, &config, &["squirmers.random.count=2"], "squirmers.list");
}

#[test]
fn an_orientation_whose_length_overflows_is_refused_not_replaced() {
    let (dir, config) = setup("orientation");
    assert_refused_at_once(&dir, &config, &["squirmers.list.0.orientation=[1e300,1e300,0.0]"], "orientation");
}

#[test]
fn resume_steps_that_overflow_are_refused_not_wrapped() {
    let (dir, config) = setup("steps-overflow");
    let out = dir.join("run");
    succeeded(run(&config, &out, &["--steps", "10"]));
    let before = snapshot(&out);
    let output = squirm(&["resume", out.to_str().unwrap(), "--steps", "18446744073709551615", "--quiet"]);
    assert_usage_error(&output, "--steps");
    assert_eq!(snapshot(&out), before);
}

#[test]
fn threads_beyond_reason_are_bad_usage() {
    let (dir, config) = setup("threads");
    assert_usage_error(&run(&config, &dir.join("run"), &["--threads", "100000"]), "--threads");
}

/// A run whose set-up takes seconds: 2000 squirmers on 81% of the plane, far past what random
/// placement reaches, so it spends all its 4 million attempts before giving up (about 2 s of
/// CPU with the placement's cell list).
fn slow_set_up(config: &str, out: &Path) -> Child {
    let slow = [
        "--set",
        "domain.length=[88.0,88.0,4.0]",
        "--set",
        "domain.cells=[176,176,8]",
        "--set",
        "squirmers.list=[]",
        "--set",
        "squirmers.confine=\"monolayer\"",
        "--set",
        "squirmers.random={count=2000,min_gap=0.0}",
    ];
    let mut args = vec!["run", config, "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(&slow);
    spawn(&args)
}

fn terminate(child: &Child) {
    let status = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
}

#[test]
fn a_signal_during_set_up_stops_cleanly() {
    let (dir, config) = setup("signal-set-up");
    let out = dir.join("run");
    let child = slow_set_up(&config, &out);
    std::thread::sleep(Duration::from_millis(300));
    terminate(&child);
    let output = child.wait_with_output().unwrap();
    assert_one_error(&output, 130, "interrupted during set-up");
    assert!(!out.join("run.toml").exists(), "nothing may be written");
}

#[test]
fn a_second_signal_stops_at_once() {
    let (dir, config) = setup("second-signal");
    let child = slow_set_up(&config, &dir.join("run"));
    std::thread::sleep(Duration::from_millis(300));
    terminate(&child);
    std::thread::sleep(Duration::from_millis(50));
    let second = Instant::now();
    terminate(&child);
    let output = child.wait_with_output().unwrap();
    assert!(second.elapsed() < Duration::from_secs(1), "the second signal took {:?}", second.elapsed());
    assert_eq!(output.status.code(), Some(130), "{}", stderr(&output));
}

#[test]
fn verify_fails_when_the_log_is_deleted() {
    let (dir, config) = setup("log-deleted");
    let out = dir.join("run");
    succeeded(run(&config, &out, &[]));
    std::fs::remove_dir_all(out.join("log")).unwrap();
    let verify = squirm(&["verify", out.to_str().unwrap()]);
    assert_eq!(verify.status.code(), Some(1), "{}", stderr(&verify));
    assert!(stderr(&verify).starts_with("error: ") && stderr(&verify).contains("log"), "{}", stderr(&verify));
}

#[test]
fn verify_and_replay_report_the_steps_a_cut_segment_lost() {
    let (dir, config) = setup("log-cut");
    let out = dir.join("run");
    succeeded(run(&config, &out, &["--steps", "20"]));
    let segment = out.join("log/segment-0000.mcap");
    let length = std::fs::metadata(&segment).unwrap().len();
    std::fs::OpenOptions::new().write(true).open(&segment).unwrap().set_len(length / 2).unwrap();
    // Resume continues from step 20 and repairs the cut segment: the steps it lost stay lost.
    succeeded(squirm(&["resume", out.to_str().unwrap(), "--steps", "4", "--quiet"]));
    let verify = squirm(&["verify", out.to_str().unwrap()]);
    assert_eq!(verify.status.code(), Some(1), "{}", stderr(&verify));
    for topic in ["/diagnostics", "/particles", "/fields/mid_z"] {
        assert!(stderr(&verify).contains(&format!("{topic}: step")), "{topic}: {}", stderr(&verify));
    }
    let replay = succeeded(squirm(&["replay", out.to_str().unwrap(), "--quiet"]));
    let warnings: Vec<String> = stderr(&replay).lines().filter(|l| l.contains("missing")).map(String::from).collect();
    assert!(warnings.iter().all(|l| l.starts_with("warning: ")), "{warnings:?}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("stats/summary.json")).unwrap()).unwrap();
    let gaps = summary["log_gaps"].as_array().unwrap();
    assert_eq!(gaps.len(), warnings.len(), "one warning per gap: {warnings:?}");
    assert!(gaps.iter().any(|g| g["topic"] == "/diagnostics" && g["last_step"] == 20), "{gaps:?}");
}

#[test]
fn repair_keeps_every_chunk_after_a_damaged_one() {
    let (dir, config) = setup("repair");
    let out = dir.join("run");
    // A checkpoint closes the chunk, so every logged step is a chunk of its own.
    succeeded(run(&config, &out, &["--set", "output.checkpoint_every=2"]));
    let segment = out.join("log/segment-0000.mcap");
    let mut bytes = std::fs::read(&segment).unwrap();
    let chunks = log_support::chunk_records(&bytes);
    assert!(chunks.len() >= 8, "{} chunks", chunks.len());
    // Damage the third chunk and tear the file as a kill would: no summary, no footer.
    let (offset, length) = chunks[2];
    bytes[offset + length / 2] ^= 0xff;
    let (last, last_length) = chunks[chunks.len() - 1];
    bytes.truncate(last + last_length);
    std::fs::write(&segment, &bytes).unwrap();

    let output = succeeded(squirm(&["resume", out.to_str().unwrap(), "--steps", "2", "--quiet"]));
    let text = stderr(&output);
    assert!(
        text.contains("1 damaged chunks with valid data after them") && text.contains(&format!("bytes {offset}..")),
        "{text}"
    );
    let torn = out.join("log/segment-0000.mcap.torn");
    assert!(text.contains(torn.to_str().unwrap()), "{text}");
    assert_eq!(std::fs::read(&torn).unwrap(), bytes, "the original is kept as it was");
    let steps: Vec<u64> = squirm::log::read_run_log(&out).unwrap().diagnostics.iter().map(|d| d.step).collect();
    let lost: Vec<u64> = (1..=11).map(|k| 2 * k).filter(|step| !steps.contains(step)).collect();
    assert_eq!(lost.len(), 1, "only the damaged chunk's step is lost: {steps:?}");
}

#[test]
fn toml_syntax_errors_and_duplicate_keys_give_line_and_column() {
    let (dir, _) = setup("toml");
    for (text, needle) in
        [("[domain]\nlength = [8.0, 8.0\n", "line 2, column 19"), ("[time]\ndt = 0.1\ndt = 0.2\n", "line 3, column 1")]
    {
        let config = dir.join("bad.toml");
        std::fs::write(&config, text).unwrap();
        assert_usage_error(&run(config.to_str().unwrap(), &dir.join("run"), &[]), needle);
    }
}

#[test]
fn a_foreign_checkpoint_is_named_not_run_toml() {
    let (dir, config) = setup("foreign");
    let out = dir.join("run");
    succeeded(run(&config, &out, &["--steps", "10"]));
    let other = dir.join("other");
    succeeded(run(&config, &other, &["--set", "fluid.re=2.0"]));
    std::fs::copy(other.join("checkpoints/step-00000020.ckpt"), out.join("checkpoints/step-00000020.ckpt")).unwrap();
    let output = squirm(&["resume", out.to_str().unwrap(), "--quiet"]);
    assert_usage_error(&output, "step-00000020.ckpt: was written by a run of another configuration");
}

#[test]
fn a_stale_temporary_checkpoint_is_removed_on_the_next_start() {
    let (dir, config) = setup("stale-tmp");
    let out = dir.join("run");
    succeeded(run(&config, &out, &["--steps", "10"]));
    let stale = out.join("checkpoints/.step-00000012.ckpt.tmp");
    std::fs::write(&stale, b"half a checkpoint").unwrap();
    let output = succeeded(squirm(&["resume", out.to_str().unwrap(), "--steps", "1", "--quiet"]));
    assert!(!stale.exists());
    assert!(stderr(&output).contains(".step-00000012.ckpt.tmp"), "{}", stderr(&output));
}

#[test]
fn numbers_in_messages_print_in_shortest_form() {
    let (dir, config) = setup("shortest");
    let tiny_box = ["domain.length=[1e-300,1e-300,1e-300]"];
    let output = run(&config, &dir.join("run"), &["--set", tiny_box[0]]);
    assert_usage_error(&output, "1e-300");
    assert!(!stderr(&output).contains("0.0000"), "{}", stderr(&output));
}

#[test]
fn degenerate_box_sizes_are_refused_naming_the_axis() {
    let (dir, config) = setup("degenerate-box");
    for (length, key) in [
        ("[1e-300,1e-300,1e-300]", "domain.length[0]"),
        ("[8.0,8.0,1e-300]", "domain.length[2]"),
        ("[5e-324,5e-324,5e-324]", "domain.length[0]"),
        ("[1e300,1e300,1e300]", "domain.length[0]"),
        ("[8.0,1e200,8.0]", "domain.length[1]"),
        ("[0.0,8.0,8.0]", "domain.length[0]"),
        ("[8.0,-8.0,8.0]", "domain.length[1]"),
        ("[8.0,8.0,inf]", "domain.length[2]"),
        ("[nan,8.0,8.0]", "domain.length[0]"),
    ] {
        // With the squirmer, and as a fluid-only box (which ran, and blew up at step 1 with NaN).
        for squirmers in [None, Some("squirmers.list=[]")] {
            let box_size = format!("domain.length={length}");
            let mut overrides = vec![box_size.as_str()];
            overrides.extend(squirmers);
            assert_refused_at_once(&dir, &config, &overrides, key);
            let output = run(&config, &dir.join("refused"), &["--set", &box_size]);
            let text = stderr(&output);
            let longest_number = text.split(|c: char| !c.is_ascii_digit()).map(str::len).max().unwrap_or(0);
            assert!(longest_number < 17, "numbers in shortest form: {text}");
        }
    }
}
