//! `squirm run --live ADDR` serves the running simulation over the Foxglove WebSocket protocol:
//! a real client (the Python `websockets` package speaking the protocol as foxglove.sdk.v1, the subprotocol of the Foxglove SDK server) connects,
//! sees every channel of the log advertised with the log's schemas, subscribes to /particles
//! and receives messages that equal the log's byte for byte; the state hash is the same as
//! without the live view.

mod common;
mod python_env;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::repo_path;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("squirm-live-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn hash(dir: &Path) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_squirm")).arg("hash").arg(dir).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8(output.stdout).unwrap()
}

#[test]
fn a_real_client_receives_the_logs_messages_and_the_result_is_unchanged() {
    let dir = scratch("client");
    let case = repo_path("runs/regression/monolayer_wedge.toml");
    let script = repo_path("tests/python/foxglove_live_client.py");
    let port = free_port();
    let common_args = ["--quiet", "--set", "output.log_every=2", "--set", "output.foxglove=true"];
    // Long enough never to end by itself: it is stopped by SIGTERM once the client has its
    // messages, and the straight run without the live view then goes to the same step.
    let mut run = Command::new(env!("CARGO_BIN_EXE_squirm"))
        .arg("run")
        .arg(&case)
        .arg("--out")
        .arg(dir.join("live"))
        .args(common_args)
        .args(["--steps", "1000000"])
        .args(["--live", &format!("127.0.0.1:{port}")])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let received = dir.join("received.json");
    let client = Command::new(python_env::python())
        .arg(&script)
        .args(["receive", &format!("ws://127.0.0.1:{port}"), "5"])
        .arg(&received)
        .output()
        .unwrap();
    let terminated = Command::new("kill").args(["-TERM", &run.id().to_string()]).status().unwrap();
    assert!(terminated.success());
    let status = run.wait().unwrap();
    let run_stderr = std::io::read_to_string(run.stderr.take().unwrap()).unwrap();
    assert!(
        client.status.success(),
        "client: {}{}",
        String::from_utf8_lossy(&client.stdout),
        String::from_utf8_lossy(&client.stderr)
    );
    assert_eq!(status.code(), Some(130), "run --live did not stop cleanly on SIGTERM: {run_stderr}");

    let compared = Command::new(python_env::python())
        .arg(&script)
        .arg("compare")
        .arg(dir.join("live/log/segment-0000.mcap"))
        .arg(&received)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&compared.stdout);
    assert!(compared.status.success(), "{stdout}{}", String::from_utf8_lossy(&compared.stderr));
    assert!(stdout.contains("ok: 5 live /particles messages equal the log"), "{stdout}");

    let live_hash = hash(&dir.join("live"));
    let step =
        live_hash.split_whitespace().find_map(|field| field.strip_prefix("step=")).expect("step= in the hash line");
    let plain = Command::new(env!("CARGO_BIN_EXE_squirm"))
        .arg("run")
        .arg(&case)
        .arg("--out")
        .arg(dir.join("plain"))
        .args(common_args)
        .args(["--steps", step])
        .output()
        .unwrap();
    assert!(plain.status.success(), "{}", String::from_utf8_lossy(&plain.stderr));
    assert_eq!(live_hash, hash(&dir.join("plain")), "the live view changed the result");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_live_address_is_one_usage_error() {
    let output = Command::new(env!("CARGO_BIN_EXE_squirm"))
        .args(["run", "--live", "not-an-address", "--steps", "1"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(text.lines().next().unwrap_or("").starts_with("error:"), "{text}");
    assert!(text.contains("--live"), "{text}");
}
