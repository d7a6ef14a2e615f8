//! The `/foxglove/*` messages of a real run's log are valid against Foxglove's official JSON
//! Schemas (`@foxglove/schemas` from npm, validated with Ajv in Node; see tests/node_env), so
//! the hand-written copies in `schemas/` cannot drift from what Foxglove's panels expect. The
//! run is the monolayer wedge regression case through the binary, with squirmers, a wedge and
//! a field plane: every primitive kind squirm draws appears.

mod node_env;

use std::io::Write;
use std::process::Command;

#[test]
fn foxglove_messages_of_a_run_are_valid_against_foxglove_schemas() {
    let dir = std::env::temp_dir().join(format!("squirm-foxglove-official-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/runs/regression/monolayer_wedge.toml");
    let output = Command::new(env!("CARGO_BIN_EXE_squirm"))
        .args(["run", config, "--out"])
        .arg(&dir)
        .args(["--steps", "10", "--set", "output.foxglove=true", "--quiet"])
        .output()
        .expect("run squirm");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));

    let bytes = std::fs::read(dir.join("log/segment-0000.mcap")).expect("read the segment");
    let messages = dir.join("foxglove-messages.jsonl");
    let mut lines = std::io::BufWriter::new(std::fs::File::create(&messages).expect("create"));
    let mut written = std::collections::BTreeMap::<String, usize>::new();
    for message in mcap::MessageStream::new(&bytes).expect("MCAP") {
        let message = message.expect("message");
        if !message.channel.topic.starts_with("/foxglove/") {
            continue;
        }
        let schema = message.channel.schema.as_ref().expect("a schema").name.clone();
        let payload: serde_json::Value = serde_json::from_slice(&message.data).expect("JSON payload");
        let line = serde_json::json!({ "schema": schema, "topic": message.channel.topic, "message": payload });
        writeln!(lines, "{line}").expect("write");
        *written.entry(schema).or_default() += 1;
    }
    lines.flush().expect("flush");
    drop(lines);
    // Steps 5 and 10 log particles and obstacles (a scene update each); step 10 the field.
    assert_eq!(written.get("foxglove.SceneUpdate"), Some(&4), "{written:?}");
    assert_eq!(written.get("foxglove.Grid"), Some(&1), "{written:?}");

    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/node/validate_foxglove_messages.js");
    let output = node_env::node().arg(script).arg(&messages).output().expect("run node");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}{}", String::from_utf8_lossy(&output.stderr));
    for (schema, count) in &written {
        assert!(stdout.lines().any(|line| line == format!("{schema} {count}")), "{schema} {count} not in: {stdout}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
