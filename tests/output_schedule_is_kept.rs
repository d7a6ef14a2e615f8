//! The output schedule of a real run (the binary, a Taylor-Green vortex of
//! runs/regression/taylor_green_periodic.toml, 30 steps): diagnostics every `log_every` = 5
//! steps, field planes every `field_every` = 10, checkpoints every `checkpoint_every` = 5 with
//! only the newest `keep_checkpoints` = 2 kept (steps 25 and 30), and the field plane's values
//! those of the exact Taylor-Green solution u = sin x cos y F, v = -cos x sin y F, w = 0,
//! F = exp(-2 t / Re) (REFERENCES.md, "Fluid solver") at the plane's cell centres, to 0.01 (the
//! 2nd-order error at 32^2 and the half-cell face average are below 0.006).
//!
//! Checked against hand mutations (each reverted):
//! - `checkpoint::prune(&directory, keep_checkpoints + 1)` in src/cli/session.rs: checkpoints
//!   20, 25, 30 left, fails;
//! - the field cadence read from `log_every` in `OutputSchedule::write_due`: planes at
//!   5, 10, .., 30, fails;
//! - the plane's u written from the v samples in src/simulation/observe.rs: differs from
//!   Taylor-Green by 0.98, fails.

mod common;

use std::process::Command;

#[test]
fn diagnostics_planes_and_checkpoints_follow_the_schedule_and_the_plane_is_right() {
    let dir = common::Scratch::new("schedule", "run");
    let output = Command::new(env!("CARGO_BIN_EXE_squirm"))
        .args([
            "run",
            common::repo_path("runs/regression/taylor_green_periodic.toml").to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--quiet",
            "--set",
            "time.steps=30",
            "--set",
            "output.log_every=5",
            "--set",
            "output.field_every=10",
            "--set",
            "output.checkpoint_every=5",
            "--set",
            "output.keep_checkpoints=2",
        ])
        .output()
        .expect("run squirm");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));

    let log = squirm::log::read_run_log(&dir).expect("the log reads");
    let steps: Vec<u64> = log.diagnostics.iter().map(|d| d.step).collect();
    assert_eq!(steps, vec![5, 10, 15, 20, 25, 30], "diagnostics cadence");
    let planes = log.fields.get("mid_z").expect("the default mid_z plane");
    let plane_steps: Vec<u64> = planes.iter().map(|p| p.step).collect();
    assert_eq!(plane_steps, vec![10, 20, 30], "field_every cadence");

    let mut checkpoints: Vec<String> = std::fs::read_dir(dir.join("checkpoints"))
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    checkpoints.sort();
    assert_eq!(checkpoints, ["step-00000025.ckpt", "step-00000030.ckpt"], "keep_checkpoints = 2");

    let reynolds = 10.0;
    for plane in planes {
        let decay = (-2.0 * plane.time / reynolds).exp();
        let (u, v, w) = (&plane.u, &plane.v, &plane.w);
        let [nx, ny] = [plane.size[0] as usize, plane.size[1] as usize];
        assert_eq!((nx, ny), (32, 32));
        let mut worst: f64 = 0.0;
        for j in 0..ny {
            for i in 0..nx {
                let x = plane.origin[0] + i as f64 * plane.spacing;
                let y = plane.origin[1] + j as f64 * plane.spacing;
                let n = i + nx * j;
                worst = worst
                    .max((u[n] - x.sin() * y.cos() * decay).abs())
                    .max((v[n] + x.cos() * y.sin() * decay).abs())
                    .max(w[n].abs());
            }
        }
        assert!(worst < 0.01, "step {}: plane differs from Taylor-Green by {worst}", plane.step);
    }
}
