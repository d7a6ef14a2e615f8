//! Issue 14: a run split into z slabs over MPI ranks (`mpirun -n P squirm run`) is the run of
//! one process bit for bit. For fluid runs with periodic, wall and far-field z, and for the
//! regression cases with bodies (squirmers, obstacles, collisions) in the explicit and the
//! implicit coupling, on P = 1 to 4, the last checkpoint's state hash (as `squirm hash` prints it) and the log's
//! payload hash are those of the library's one-rank simulation, the threaded code path of the
//! binary without MPI (for the regression cases also the golden hashes of
//! `runs/regression/golden.json`); a checkpoint written on 3 ranks, with or without bodies,
//! resumes on 2, and on one process, to the straight run's state; SIGTERM to `mpirun`, or to
//! one rank alone, stops every rank after the same step with a checkpoint that verifies and
//! resumes (on 3 ranks) to the straight run's state; a split that does not fit is refused
//! with one `error:` line and exit 2.
//!
//! Built only with `--features mpi` (`.ci/run`); runs the real `mpirun` (Open MPI),
//! oversubscribed, with one worker thread per rank.
#![cfg(feature = "mpi")]

mod common;

use std::path::Path;
use std::process::{Command, Output};
use std::sync::Mutex;

use common::cli::{scratch, squirm, stderr};
use common::{load_case, run_and_hash};
use squirm::log::{PayloadHash, read_run_log};
use squirm::simulation::Simulation;

const CASE: &str = "runs/regression/taylor_green_periodic.toml";

/// The three z boundaries, with a body force so that every component and the pressure move.
const CASES: [(&str, &[&str]); 3] = [
    ("periodic", &[]),
    ("wall", &["domain.boundary=[\"periodic\",\"periodic\",\"wall\"]", "fluid.body_force=[0.3,0.1,0.2]"]),
    ("far_field", &["domain.boundary=[\"periodic\",\"periodic\",\"far-field\"]", "fluid.body_force=[0.3,0.1,0.2]"]),
];

/// One `mpirun` at a time: concurrent ones race to create Open MPI's session folder in /tmp,
/// and the 2 cores are oversubscribed by one already.
static MPIRUN: Mutex<()> = Mutex::new(());

/// `squirm ARGS` on `ranks` ranks; a job still running after two minutes (ranks waiting for
/// each other) is killed, and fails.
fn mpirun(ranks: usize, args: &[&str]) -> Output {
    let _one_at_a_time = one_mpirun_at_a_time();
    mpirun_command(ranks, args).output().expect("mpirun runs (Open MPI installed)")
}

fn one_mpirun_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    MPIRUN.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// `mpirun ... squirm ARGS --threads 1 --quiet`, not started.
fn mpirun_command(ranks: usize, args: &[&str]) -> Command {
    let mut command = Command::new("mpirun");
    let ranks = ranks.to_string();
    let launcher = ["--oversubscribe", "--allow-run-as-root", "--timeout", "120", "-n", &ranks];
    command.args(launcher).arg(env!("CARGO_BIN_EXE_squirm")).args(args).args(["--threads", "1", "--quiet"]);
    command
}

fn with_overrides<'a>(mut args: Vec<&'a str>, overrides: &[&'a str]) -> Vec<&'a str> {
    for assignment in overrides {
        args.extend(["--set", assignment]);
    }
    args
}

/// The state hash of the newest checkpoint of `run`, as `squirm hash` prints it.
fn state_hash(run: &Path) -> String {
    newest_checkpoint(run).0
}

/// `squirm hash RUN`: the newest checkpoint's state hash and step.
fn newest_checkpoint(run: &Path) -> (String, u64) {
    let output = squirm(&["hash", run.to_str().unwrap()]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = String::from_utf8(output.stdout).unwrap();
    let step = text.split_whitespace().find_map(|word| word.strip_prefix("step=")).unwrap().parse().unwrap();
    (text.split_whitespace().next().unwrap().to_string(), step)
}

fn payload_hash(run: &Path) -> String {
    PayloadHash::of_log(&read_run_log(run).expect("the log reads back")).to_hex().to_string()
}

#[test]
fn fluid_runs_on_1_to_4_ranks_match_one_process() {
    for (name, overrides) in CASES {
        assert_runs_on_1_to_4_ranks_match_one_process(name, CASE, overrides, name == "periodic");
    }
}

/// The cases of `tests/regression_hashes.rs` with bodies in the explicit coupling: pushers in a
/// monolayer with collisions around a free wedge between walls, 3-D pullers and a fixed sphere
/// with far-field z; and the latter with a squirmer by the lower end of z, whose stencils reach
/// past the last plane (their nodes there weigh nothing), and with a periodic z and a squirmer
/// across its seam (stencils of the last rank's planes reach rank 0's).
const BODY_CASES: [(&str, &str, &[&str], bool); 4] = [
    ("monolayer_wedge", "runs/regression/monolayer_wedge.toml", &[], true),
    ("free_3d_far_field", "runs/regression/free_3d_far_field.toml", &[], true),
    (
        "free_3d_at_the_end",
        "runs/regression/free_3d_far_field.toml",
        &["squirmers.list.0.position=[2.5,4.0,1.05]"],
        false,
    ),
    (
        "free_3d_across_the_seam",
        "runs/regression/free_3d_far_field.toml",
        &["domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]", "squirmers.list.0.position=[2.5,4.0,0.3]"],
        false,
    ),
];

/// The regression cases of the implicit coupling (Roma's kernel: a halo of two planes; the
/// point responses measured on every rank; the iteration's mismatches gathered as above).
const IMPLICIT_CASES: [(&str, &str, &[&str], bool); 2] = [
    ("monolayer_wedge_implicit", "runs/regression/monolayer_wedge.toml", &["forcing.coupling=\"implicit\""], true),
    ("free_3d_far_field_implicit", "runs/regression/free_3d_far_field.toml", &["forcing.coupling=\"implicit\""], true),
];

#[test]
fn runs_with_bodies_on_1_to_4_ranks_match_one_process() {
    for (name, case, overrides, golden) in BODY_CASES {
        assert_runs_on_1_to_4_ranks_match_one_process(name, case, overrides, golden);
    }
}

/// `case` with `overrides` run by `mpirun` on 1 to 4 ranks ends on the state hash and log
/// payload hash of the library's one-rank simulation (and, if `golden`, those of
/// `runs/regression/golden.json`, which the binary without MPI is held to).
fn assert_runs_on_1_to_4_ranks_match_one_process(name: &str, case: &str, overrides: &[&str], golden: bool) {
    let config = load_case(case, overrides);
    let mut simulation = Simulation::new(&config).unwrap();
    let mut payloads = PayloadHash::new();
    let expected_state = run_and_hash(&mut simulation, config.time.steps, &mut payloads);
    let expected_payload = payloads.finalize().to_hex().to_string();
    if golden {
        let golden = std::fs::read_to_string(common::repo_path("runs/regression/golden.json")).unwrap();
        assert!(golden.contains(&expected_state) && golden.contains(&expected_payload), "{name}: golden hashes");
    }
    for ranks in 1..=4 {
        let out = scratch("split_runs", &format!("{name}-{ranks}"));
        let case = common::repo_path(case);
        let args = with_overrides(vec!["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()], overrides);
        let run = mpirun(ranks, &args);
        assert!(run.status.success(), "{name} on {ranks} ranks: {}", stderr(&run));
        assert_eq!(state_hash(&out), expected_state, "{name} on {ranks} ranks: state hash");
        assert_eq!(payload_hash(&out), expected_payload, "{name} on {ranks} ranks: log payload hash");
    }
}

#[test]
fn runs_with_bodies_in_the_implicit_coupling_on_1_to_4_ranks_match_one_process() {
    for (name, case, overrides, golden) in IMPLICIT_CASES {
        assert_runs_on_1_to_4_ranks_match_one_process(name, case, overrides, golden);
    }
}

#[test]
fn a_checkpoint_of_3_ranks_resumes_on_2_and_on_one_process() {
    let (_, overrides) = CASES[1];
    assert_checkpoint_of_3_ranks_resumes("fluid", CASE, overrides);
}

#[test]
fn a_checkpoint_of_3_ranks_with_bodies_resumes_on_2_and_on_one_process() {
    assert_checkpoint_of_3_ranks_resumes("bodies", "runs/regression/monolayer_wedge.toml", &[]);
    // The implicit coupling resumes with lambda from the checkpoint and re-measures its point
    // responses on every rank.
    let implicit = ["forcing.coupling=\"implicit\""];
    assert_checkpoint_of_3_ranks_resumes("implicit", "runs/regression/monolayer_wedge.toml", &implicit);
}

/// `case` run for 11 steps on 3 ranks (a checkpoint at step 10 and at the end), then resumed on
/// 2 ranks, and on one process, to its end: the straight run's state.
fn assert_checkpoint_of_3_ranks_resumes(name: &str, case: &str, overrides: &[&str]) {
    let config = load_case(case, overrides);
    let mut simulation = Simulation::new(&config).unwrap();
    let straight = run_and_hash(&mut simulation, config.time.steps, &mut PayloadHash::new());
    let remaining = (config.time.steps - 11).to_string();
    let case = common::repo_path(case);
    for (resumed, resume_on) in [("on-2-ranks", Some(2)), ("on-one-process", None)] {
        let out = scratch("split_runs", &format!("resume-{name}-{resumed}"));
        let out_text = out.to_str().unwrap();
        let args = with_overrides(vec!["run", case.to_str().unwrap(), "--out", out_text, "--steps", "11"], overrides);
        let first = mpirun(3, &args);
        assert!(first.status.success(), "{name}: first half on 3 ranks: {}", stderr(&first));
        let resume_args = ["resume", out_text, "--steps", &remaining];
        let second = match resume_on {
            Some(ranks) => mpirun(ranks, &resume_args),
            None => squirm(&[&resume_args[..], &["--quiet"]].concat()),
        };
        assert!(second.status.success(), "{name}: resume {resumed}: {}", stderr(&second));
        assert_eq!(state_hash(&out), straight, "{name}: resumed {resumed}: state hash");
    }
}

/// Who gets the SIGTERM.
#[derive(Clone, Copy, PartialEq)]
enum Signalled {
    Mpirun,
    /// One rank alone (the first child of mpirun): the others learn of it only by agreeing.
    OneRank,
}

#[test]
fn sigterm_to_mpirun_stops_every_rank_at_one_step_with_a_resumable_checkpoint() {
    stop_and_resume(Signalled::Mpirun);
}

#[test]
fn sigterm_to_one_rank_stops_every_rank_at_one_step_with_a_resumable_checkpoint() {
    stop_and_resume(Signalled::OneRank);
}

/// Stop a 2-rank run by SIGTERM to `whom` once it has checkpointed; the folder must verify and
/// resume on 3 ranks to the straight run's state.
fn stop_and_resume(whom: Signalled) {
    // A longer run (64^2 x 16 cells) so that the signal arrives while it steps.
    let (_, wall) = CASES[1];
    let larger = ["domain.cells=[64,64,16]", "domain.length=[6.283185307179586,6.283185307179586,1.5707963267948966]"];
    let overrides: Vec<&str> = wall.iter().copied().chain(larger).collect();
    let out = scratch("split_runs", if whom == Signalled::Mpirun { "sigterm-mpirun" } else { "sigterm-rank" });
    let case = common::repo_path(CASE);
    let run = vec!["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--steps", "100000"];
    let args = with_overrides(run, &overrides);
    let one_at_a_time = one_mpirun_at_a_time();
    let job = mpirun_command(2, &args).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let first_checkpoint = out.join("checkpoints/step-00000025.ckpt");
    let started = std::time::Instant::now();
    while !first_checkpoint.exists() {
        assert!(started.elapsed().as_secs() < 120, "no checkpoint after two minutes");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let target = match whom {
        Signalled::Mpirun => job.id().to_string(),
        Signalled::OneRank => {
            let children = std::fs::read_to_string(format!("/proc/{0}/task/{0}/children", job.id())).unwrap();
            children.split_whitespace().next().expect("a rank").to_string()
        }
    };
    let kill = Command::new("kill").args(["-TERM", &target]).status().unwrap();
    assert!(kill.success());
    let stopped = job.wait_with_output().unwrap();
    drop(one_at_a_time);
    let verify = squirm(&["verify", out.to_str().unwrap()]);
    assert!(verify.status.success(), "the stopped folder verifies: {} / {}", stderr(&verify), stderr(&stopped));
    let (_, stop_step) = newest_checkpoint(&out);
    assert!(stop_step > 25 && stop_step < 100000, "stopped at step {stop_step}: {}", stderr(&stopped));
    let resumed = mpirun(3, &["resume", out.to_str().unwrap(), "--steps", "5"]);
    assert!(resumed.status.success(), "resume on 3 ranks: {}", stderr(&resumed));
    let mut config = load_case(CASE, &overrides);
    config.time.steps = stop_step + 5;
    let mut simulation = Simulation::new(&config).unwrap();
    let straight = run_and_hash(&mut simulation, config.time.steps, &mut PayloadHash::new());
    assert_eq!(state_hash(&out), straight, "stopped at {stop_step} on 2 ranks, resumed on 3: the straight run's state");
}

#[test]
fn a_split_thinner_than_the_halo_is_refused() {
    let thin = ["domain.cells=[32,32,6]", "domain.length=[6.283185307179586,6.283185307179586,1.1780972450961724]"];
    assert_refused_on_4_ranks("thin", CASE, &thin, &["domain.cells", "6 z planes"]);
}

/// `squirm run CASE` with `overrides` on 4 ranks: exit 2, one `error:` line (rank 0's) naming
/// every one of `needles`, nothing written.
fn assert_refused_on_4_ranks(name: &str, case: &str, overrides: &[&str], needles: &[&str]) {
    let out = scratch("split_runs", &format!("refused-{name}"));
    let case = common::repo_path(case);
    let run =
        mpirun(4, &with_overrides(vec!["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()], overrides));
    let text = stderr(&run);
    assert_eq!(run.status.code(), Some(2), "{text}");
    let errors: Vec<&str> = text.lines().filter(|line| line.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "one error line, from rank 0: {text}");
    assert!(needles.iter().all(|needle| errors[0].contains(needle)), "{needles:?} named: {text}");
    assert!(!text.contains("panicked") && !text.contains("internal error"), "{text}");
    assert!(!out.join("run.toml").exists(), "nothing written");
}
