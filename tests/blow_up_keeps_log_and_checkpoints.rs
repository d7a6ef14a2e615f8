//! A run that blows up mid-way leaves a complete, closed log of every step logged before the
//! blow-up and intact checkpoints, none of the blown-up state. The blow-up step is predicted
//! from outside the code: a uniform body force F on fluid at rest in a periodic box gives the
//! uniform flow u = F t exactly (no convection, viscosity or pressure acts on a uniform field),
//! so the CFL number dt (|u| + |v| + |w|)max / dx = F n dt^2 / dx first exceeds time.cfl_limit =
//! 1 at step n = ceil(dx / (F dt^2)). F is chosen to put the crossing at n = 36.5, so the run
//! stops at step 37, after logging steps 5 .. 35 (log_every 5) and checkpointing 10, 20, 30.
//!
//! Checked against hand mutations of the blow-up path of `run` in src/cli/mod.rs (each
//! reverted):
//! - the session leaked instead of dropped (`std::mem::forget(session)`): the segment is torn
//!   ("no summary or footer"), the reader warns, fails;
//! - the session finished as on success (`session.finish(&simulation)?`): a checkpoint of the
//!   blown-up step 37 is written, fails on the checkpoint list.

mod common;

use std::process::Command;

use common::repo_path;

#[test]
fn blow_up_at_step_37_keeps_a_closed_log_and_the_earlier_checkpoints() {
    let dir = common::Scratch::new("blowup", "run");
    let dx = 2.0 * std::f64::consts::PI / 32.0;
    let dt = 0.01;
    let force = dx / (36.5 * dt * dt);
    let output = Command::new(env!("CARGO_BIN_EXE_squirm"))
        .args([
            "run",
            repo_path("runs/regression/taylor_green_periodic.toml").to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--quiet",
            "--set",
            "fluid.initial=rest",
            "--set",
            &format!("fluid.body_force=[{force},0.0,0.0]"),
            "--set",
            "time.steps=100",
            "--set",
            "time.cfl_limit=1.0",
            "--set",
            "output.log_every=5",
            "--set",
            "output.checkpoint_every=10",
            "--set",
            "output.keep_checkpoints=10",
            "--set",
            "output.field_every=1000",
        ])
        .output()
        .expect("run squirm");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("step 37") && stderr.contains("CFL"), "{stderr}");

    // The log: every logged step before the blow-up, in segments that were closed (summary,
    // footer), with nothing dropped.
    let log = squirm::log::read_run_log(&dir).expect("the log reads");
    assert!(log.warnings.is_empty(), "{:?}", log.warnings);
    let steps: Vec<u64> = log.diagnostics.iter().map(|d| d.step).collect();
    assert_eq!(steps, vec![5, 10, 15, 20, 25, 30, 35]);
    // The logged CFL number is that of the exact uniform acceleration u = F t.
    for record in &log.diagnostics {
        let u = force * record.time;
        let cfl = u * dt / dx;
        assert!((record.cfl - cfl).abs() < 1e-9 * cfl, "step {}: cfl {} against {cfl}", record.step, record.cfl);
    }
    for (_, path) in squirm::log::segment_paths(&dir).unwrap() {
        let report = squirm::log::verify_segment(&path).expect("the segment verifies");
        assert!(report.complete, "{}: not closed", path.display());
    }

    // The checkpoints: exactly those of steps 10, 20, 30, each verifying.
    let mut checkpoints: Vec<String> = std::fs::read_dir(dir.join("checkpoints"))
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    checkpoints.sort();
    assert_eq!(checkpoints, ["step-00000010.ckpt", "step-00000020.ckpt", "step-00000030.ckpt"]);
    let verify = Command::new(env!("CARGO_BIN_EXE_squirm")).args(["verify", dir.to_str().unwrap()]).output().unwrap();
    assert!(verify.status.success(), "{}", String::from_utf8_lossy(&verify.stderr));
}
