//! Issue 14: a run split over MPI ranks (`mpirun -n P squirm run`), in z slabs or in pencils
//! (`--ranks-grid P1xP2`: P1 ranks along z, P2 along y), is the run of one process bit for bit.
//! For fluid runs with periodic, wall and far-field z, and for the regression cases with bodies
//! (squirmers, obstacles, collisions) in the explicit and the implicit coupling, on P = 1 to 4
//! in slabs and on the pencils 1x2, 2x2, 1x3 and 1x4, the last checkpoint's state hash (as
//! `squirm hash` prints it) and the log's payload hash are those of the library's one-rank
//! simulation, the threaded code path of the binary without MPI (for the regression cases also
//! the golden hashes of `runs/regression/golden.json`); a checkpoint written on 3 ranks, with
//! or without bodies, resumes on 2, and on one process, and one written on 2x2 pencils resumes
//! on 3 slabs and on one process, to the straight run's state; SIGTERM to `mpirun`, or to one
//! rank alone, stops every rank after the same step with a checkpoint that verifies and resumes
//! (on 3 ranks) to the straight run's state; a split that does not fit (pencils thinner than
//! the halo, more ranks than x wavenumbers, a layout that is not the rank count, a malformed
//! `--ranks-grid`) is refused with one `error:` line and exit 2.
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

/// Where a run goes: the ranks `mpirun` starts and the `--ranks-grid` it is given, if any.
type Layout = (usize, Option<&'static str>);

/// Slabs on 1 to 4 ranks, the layout each rank count picks (`--ranks-grid` not given).
const SLABS: [Layout; 4] = [(1, None), (2, None), (3, None), (4, None)];

/// Pencils split along y, or along y and z, with even and uneven shares of the rows.
const PENCILS: [Layout; 4] = [(2, Some("1x2")), (4, Some("2x2")), (3, Some("1x3")), (4, Some("1x4"))];

#[test]
fn fluid_runs_on_1_to_4_ranks_match_one_process() {
    for (name, overrides) in CASES {
        assert_runs_match_one_process(name, CASE, overrides, name == "periodic", &SLABS);
    }
}

#[test]
fn fluid_runs_on_pencils_match_one_process() {
    for (name, overrides) in CASES {
        assert_runs_match_one_process(name, CASE, overrides, name == "periodic", &PENCILS);
    }
}

/// The cases of `tests/regression_hashes.rs` with bodies in the default, implicit coupling
/// (Roma's kernel: a halo of two planes; the point responses measured on every rank; the
/// iteration's mismatches gathered in point order): pushers in a
/// monolayer with collisions around a free wedge between walls, 3-D pullers and a fixed sphere
/// with far-field z; and the latter with a squirmer by the lower end of z, whose stencils reach
/// past the last plane (their nodes there weigh nothing), and with a periodic z and a squirmer
/// across its seam (stencils of the last rank's planes reach rank 0's); and pushers in a
/// monolayer of a periodic box, whose responses near the points take the window
/// (`spectral::window`) over the 13 planes they reach, split between two layers on 4 ranks.
const BODY_CASES: [(&str, &str, &[&str], bool); 5] = [
    ("monolayer_wedge", "runs/regression/monolayer_wedge.toml", &[], true),
    ("monolayer_periodic", "runs/regression/monolayer_periodic.toml", &[], true),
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

/// The regression cases in the paper's explicit scheme (the trilinear kernel: a halo of one
/// plane; one interpolation and one spread a step).
const EXPLICIT_CASES: [(&str, &str, &[&str], bool); 2] = [
    ("monolayer_wedge_explicit", "runs/regression/monolayer_wedge.toml", &["forcing.coupling=\"explicit\""], true),
    ("free_3d_far_field_explicit", "runs/regression/free_3d_far_field.toml", &["forcing.coupling=\"explicit\""], true),
];

#[test]
fn runs_with_bodies_on_1_to_4_ranks_match_one_process() {
    for (name, case, overrides, golden) in BODY_CASES {
        assert_runs_match_one_process(name, case, overrides, golden, &SLABS);
    }
}

/// A case of `PENCIL_BODY_CASES`: name, configuration, overrides, whether the golden hashes hold
/// it, and its layouts.
type PencilCase = (&'static str, &'static str, &'static [&'static str], bool, &'static [Layout]);

/// The regression cases with bodies on pencils (each point's value computed by the rank of its
/// stencil's first row and plane, reading the kernel's halo rows, planes and the corner between
/// them); and a squirmer across both seams of a periodic box, on the rank holding row 0 and
/// plane 0, whose stencils reach the last strip's rows and the last layer's planes.
const PENCIL_BODY_CASES: [PencilCase; 5] = [
    (
        "monolayer_periodic_pencils",
        "runs/regression/monolayer_periodic.toml",
        &[],
        true,
        &[(4, Some("2x2")), (2, Some("1x2"))],
    ),
    (
        "monolayer_wedge_pencils",
        "runs/regression/monolayer_wedge.toml",
        &[],
        true,
        &[(4, Some("2x2")), (3, Some("1x3"))],
    ),
    (
        "free_3d_far_field_pencils",
        "runs/regression/free_3d_far_field.toml",
        &[],
        true,
        &[(4, Some("2x2")), (4, Some("1x4"))],
    ),
    (
        "free_3d_across_both_seams",
        "runs/regression/free_3d_far_field.toml",
        &["domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]", "squirmers.list.0.position=[2.5,0.3,0.3]"],
        false,
        &[(4, Some("2x2"))],
    ),
    (
        "monolayer_wedge_explicit_pencils",
        "runs/regression/monolayer_wedge.toml",
        &["forcing.coupling=\"explicit\""],
        true,
        &[(4, Some("2x2"))],
    ),
];

#[test]
fn runs_with_bodies_on_pencils_match_one_process() {
    for (name, case, overrides, golden, layouts) in PENCIL_BODY_CASES {
        assert_runs_match_one_process(name, case, overrides, golden, layouts);
    }
}

/// `--ranks-grid LAYOUT` after `args`, if a layout is given.
fn with_layout<'a>(mut args: Vec<&'a str>, layout: Option<&'a str>) -> Vec<&'a str> {
    if let Some(layout) = layout {
        args.extend(["--ranks-grid", layout]);
    }
    args
}

/// `case` with `overrides` run by `mpirun` on each of `layouts` (ranks and `--ranks-grid`)
/// ends on the state hash and log payload hash of the library's one-rank simulation (and, if
/// `golden`, those of `runs/regression/golden.json`, which the binary without MPI is held to).
fn assert_runs_match_one_process(name: &str, case: &str, overrides: &[&str], golden: bool, layouts: &[Layout]) {
    let config = load_case(case, overrides);
    let mut simulation = Simulation::new(&config).unwrap();
    let mut payloads = PayloadHash::new();
    let expected_state = run_and_hash(&mut simulation, config.time.steps, &mut payloads);
    let expected_payload = payloads.finalize().to_hex().to_string();
    if golden {
        let golden = std::fs::read_to_string(common::repo_path("runs/regression/golden.json")).unwrap();
        assert!(golden.contains(&expected_state) && golden.contains(&expected_payload), "{name}: golden hashes");
    }
    for &(ranks, layout) in layouts {
        let split = layout.map_or(format!("{ranks} ranks"), |layout| format!("{layout} ranks"));
        let out = scratch("split_runs", &format!("{name}-{}", layout.unwrap_or(&ranks.to_string())));
        let case = common::repo_path(case);
        let args = with_overrides(vec!["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()], overrides);
        let run = mpirun(ranks, &with_layout(args, layout));
        assert!(run.status.success(), "{name} on {split}: {}", stderr(&run));
        assert_eq!(state_hash(&out), expected_state, "{name} on {split}: state hash");
        assert_eq!(payload_hash(&out), expected_payload, "{name} on {split}: log payload hash");
    }
}

#[test]
fn runs_with_bodies_in_the_explicit_coupling_on_1_to_4_ranks_match_one_process() {
    for (name, case, overrides, golden) in EXPLICIT_CASES {
        assert_runs_match_one_process(name, case, overrides, golden, &SLABS);
    }
}

/// Where a checkpoint is written (ranks and layout), and where it is resumed (`None`: the
/// binary on one process, without `mpirun`).
type Moves = (Layout, [(&'static str, Option<Layout>); 2]);

/// Written on 3 slabs, resumed on 2 and on one process.
const FROM_3_SLABS: Moves = ((3, None), [("on-2-ranks", Some((2, None))), ("on-one-process", None)]);

/// Written on 2x2 pencils, resumed on 3 slabs and on one process.
const FROM_2X2_PENCILS: Moves =
    ((4, Some("2x2")), [("from-2x2-on-3x1", Some((3, Some("3x1")))), ("from-2x2-on-one-process", None)]);

#[test]
fn a_checkpoint_of_3_ranks_resumes_on_2_and_on_one_process() {
    let (_, overrides) = CASES[1];
    assert_checkpoint_resumes("fluid", CASE, overrides, FROM_3_SLABS);
}

#[test]
fn a_checkpoint_of_2x2_pencils_with_bodies_resumes_on_3_slabs_and_on_one_process() {
    assert_checkpoint_resumes("bodies", "runs/regression/monolayer_wedge.toml", &[], FROM_2X2_PENCILS);
}

#[test]
fn a_checkpoint_of_3_ranks_with_bodies_resumes_on_2_and_on_one_process() {
    // The default, implicit coupling resumes with lambda from the checkpoint and re-measures its
    // point responses on every rank.
    assert_checkpoint_resumes("bodies", "runs/regression/monolayer_wedge.toml", &[], FROM_3_SLABS);
    let explicit = ["forcing.coupling=\"explicit\""];
    assert_checkpoint_resumes("explicit", "runs/regression/monolayer_wedge.toml", &explicit, FROM_3_SLABS);
}

/// `case` run for 11 steps where `moves` says (a checkpoint at step 10 and at the end), then
/// resumed where it says, to its end: the straight run's state.
fn assert_checkpoint_resumes(name: &str, case: &str, overrides: &[&str], moves: Moves) {
    let ((first_ranks, first_layout), resumes) = moves;
    let config = load_case(case, overrides);
    let mut simulation = Simulation::new(&config).unwrap();
    let straight = run_and_hash(&mut simulation, config.time.steps, &mut PayloadHash::new());
    let remaining = (config.time.steps - 11).to_string();
    let case = common::repo_path(case);
    for (resumed, resume_on) in resumes {
        let out = scratch("split_runs", &format!("resume-{name}-{resumed}"));
        let out_text = out.to_str().unwrap();
        let args = with_overrides(vec!["run", case.to_str().unwrap(), "--out", out_text, "--steps", "11"], overrides);
        let first = mpirun(first_ranks, &with_layout(args, first_layout));
        assert!(first.status.success(), "{name}: first half on {first_ranks} ranks: {}", stderr(&first));
        let resume_args = vec!["resume", out_text, "--steps", &remaining];
        let second = match resume_on {
            Some((ranks, layout)) => mpirun(ranks, &with_layout(resume_args, layout)),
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
    assert_refused_on_4_ranks("thin", CASE, &thin, Some("4x1"), &["domain.cells", "6 z planes", "at most 3 ranks"]);
    let narrow = ["domain.cells=[32,6,8]", "domain.length=[6.283185307179586,1.1780972450961724,1.5707963267948966]"];
    assert_refused_on_4_ranks("narrow", CASE, &narrow, Some("1x4"), &["domain.cells", "6 y rows", "at most 3 ranks"]);
}

#[test]
fn more_ranks_along_y_than_x_wavenumbers_are_refused() {
    let short = ["domain.cells=[4,32,8]", "domain.length=[0.7853981633974483,6.283185307179586,1.5707963267948966]"];
    assert_refused_on_4_ranks("short", CASE, &short, Some("1x4"), &["domain.cells", "3 x wavenumbers"]);
}

#[test]
fn a_layout_that_is_not_the_rank_count_or_malformed_is_refused() {
    assert_refused_on_4_ranks("layout", CASE, &[], Some("2x3"), &["--ranks-grid", "2x3 is 6 ranks", "has 4"]);
    assert_refused_on_4_ranks("malformed", CASE, &[], Some("2by2"), &["--ranks-grid", "'2by2' is not P1xP2"]);
    let out = scratch("split_runs", "refused-one-process");
    let case = common::repo_path(CASE);
    let run = squirm(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--ranks-grid", "2x1"]);
    assert_one_error_line(&run, &["--ranks-grid", "2x1 is 2 ranks, the job has 1"]);
    assert!(!out.join("run.toml").exists(), "nothing written");
    // `resume` refuses alike, and the folder resumes afterwards.
    let out = scratch("split_runs", "refused-resume");
    let out_text = out.to_str().unwrap();
    assert!(squirm(&["run", case.to_str().unwrap(), "--out", out_text, "--quiet"]).status.success());
    let resume = mpirun(4, &["resume", out_text, "--steps", "5", "--ranks-grid", "2x3"]);
    assert_one_error_line(&resume, &["--ranks-grid", "2x3 is 6 ranks", "has 4"]);
    let resumed = mpirun(4, &["resume", out_text, "--steps", "5", "--ranks-grid", "1x4"]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
}

/// `squirm run CASE` with `overrides` (and `--ranks-grid LAYOUT`) on 4 ranks: exit 2, one
/// `error:` line (rank 0's) naming every one of `needles`, nothing written.
fn assert_refused_on_4_ranks(name: &str, case: &str, overrides: &[&str], layout: Option<&str>, needles: &[&str]) {
    let out = scratch("split_runs", &format!("refused-{name}"));
    let case = common::repo_path(case);
    let args = with_overrides(vec!["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()], overrides);
    let run = mpirun(4, &with_layout(args, layout));
    assert_one_error_line(&run, needles);
    assert!(!out.join("run.toml").exists(), "nothing written");
}

/// Exit 2, one `error:` line naming every one of `needles`, no panic.
fn assert_one_error_line(run: &Output, needles: &[&str]) {
    let text = stderr(run);
    assert_eq!(run.status.code(), Some(2), "{text}");
    let errors: Vec<&str> = text.lines().filter(|line| line.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "one error line, from rank 0: {text}");
    assert!(needles.iter().all(|needle| errors[0].contains(needle)), "{needles:?} named: {text}");
    assert!(!text.contains("panicked") && !text.contains("internal error"), "{text}");
}
