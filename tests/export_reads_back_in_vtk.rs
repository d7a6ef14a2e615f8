//! `squirm export` writes files that the VTK library reads (the Python `vtk` package from PyPI,
//! the readers ParaView uses): grid dimensions, spacing and origin as the run's, the slice of
//! the 3-D fields at the `/fields/mid_z` coordinate equal to that message of the same step (by
//! VTK's probe filter and by the two bracketing layers), the bodies where `/particles` and
//! `/obstacles` put them. Also the command's usage errors.

mod python_env;

use std::path::Path;
use std::process::{Command, Output};

fn squirm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_squirm")).args(args).output().expect("run squirm")
}

fn text(path: &Path) -> &str {
    path.to_str().expect("UTF-8 path")
}

#[test]
fn exported_fields_and_bodies_read_back_in_vtk_and_match_the_log() {
    let dir = std::env::temp_dir().join(format!("squirm-export-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = dir.join("run");
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/runs/regression/monolayer_wedge.toml");
    // Steps 10: a checkpoint (checkpoint_every 10) and a /fields/mid_z sample (field_every 10).
    let output = squirm(&["run", config, "--out", text(&run), "--steps", "10", "--quiet"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let fields = dir.join("fields.vti");
    let output = squirm(&["export", text(&run), "--step", "10", "--out", text(&fields)]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let bodies = dir.join("fields-bodies.vtp");
    let obstacles = dir.join("fields-obstacles.vtp");
    let listed = String::from_utf8_lossy(&output.stdout);
    assert_eq!(listed.lines().collect::<Vec<_>>(), [text(&fields), text(&bodies), text(&obstacles)]);

    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/check_vtk_export.py");
    let segment = run.join("log/segment-0000.mcap");
    let output = Command::new(python_env::python())
        .arg(script)
        .args([&fields, &bodies, &obstacles, &segment])
        .arg("10")
        .output()
        .expect("run python");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}{}", String::from_utf8_lossy(&output.stderr));
    assert!(stdout.starts_with("ok: "), "{stdout}");

    // The default: the newest checkpoint, under DIR/export.
    let output = squirm(&["export", text(&run)]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(run.join("export/step-00000010.vti").exists());

    for (args, needle) in [
        (vec!["export", text(&run), "--step", "7"], "--step 7"),
        (vec!["export", text(&run), "--out", "fields.vtk"], "--out fields.vtk"),
        (vec!["export", text(&dir)], "run.toml"),
    ] {
        let output = squirm(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.starts_with("error: ") && stderr.contains(needle), "{args:?}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
