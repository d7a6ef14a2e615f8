//! The Python `mcap` reader on the log of a real run of the binary (tests/log_python_reader.rs
//! sees only segments written by the tests themselves): runs/regression/monolayer_wedge.toml
//! (squirmers, a free wedge, walls, Foxglove channels on) for 10 steps, resumed for 10 more, so
//! the log has two segments. Every segment passes tests/python/check_mcap.py (every channel
//! decoded by the indexed and the linear reader, each message valid against its schema, the
//! counts those of the statistics record and of squirm's reader); and the values that
//! tests/python/dump_values.py decodes (diagnostics, every body's position and velocity, field
//! samples from base64) are bitwise those of `squirm::log::read_run_log`.
//!
//! Checked against hand mutations (each reverted): the writer numbering each channel's
//! messages in steps of 2 (src/log/writer.rs; "/foxglove/scene: sequence 2, expected 1"), and
//! dump_values.py picking the sample after the middle one ("/fields/mid_z ... decode different
//! values"): both fail. 1.4 s, most of it building the runs.

mod common;
mod python_env;

use std::collections::BTreeMap;
use std::process::Command;

use common::cli::{squirm, stderr};
use serde_json::{Value, json};

fn python(script: &str, segment: &std::path::Path, extra: &[String]) -> String {
    let script = format!("{}/tests/python/{script}", env!("CARGO_MANIFEST_DIR"));
    let output = Command::new(python_env::python()).arg(script).arg(segment).args(extra).output().expect("python");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(output.status.success(), "{stdout}{}", String::from_utf8_lossy(&output.stderr));
    stdout
}

fn picked(values: &[f64]) -> Value {
    json!([values.len(), values[0], values[values.len() / 2], values[values.len() - 1]])
}

#[test]
fn python_reads_every_channel_of_a_real_run_as_squirm_does() {
    let dir = common::Scratch::new("python-real", "run");
    let out = dir.join("run");
    let case = common::repo_path("runs/regression/monolayer_wedge.toml");
    let run = [
        "run",
        case.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--steps",
        "10",
        "--set",
        "output.foxglove=true",
        "--quiet",
    ];
    let output = squirm(&run);
    assert!(output.status.success(), "{}", stderr(&output));
    let output = squirm(&["resume", out.to_str().unwrap(), "--steps", "10", "--quiet"]);
    assert!(output.status.success(), "{}", stderr(&output));

    let log = squirm::log::read_run_log(&out).expect("squirm reads the log");
    assert_eq!(log.segments.len(), 2, "a run and a resume");
    assert!(log.warnings.is_empty(), "{:?}", log.warnings);

    // What squirm's reader decoded, in the shape dump_values.py prints, by (topic, step).
    let mut expected: BTreeMap<(String, u64), Value> = BTreeMap::new();
    for record in &log.diagnostics {
        let values = json!({"kinetic_energy": record.kinetic_energy, "mean_velocity": record.mean_velocity});
        expected.insert(("/diagnostics".into(), record.step), json!([record.time, values]));
    }
    for record in &log.particles {
        let bodies: Vec<Value> = record
            .particles
            .iter()
            .map(|p| json!({"id": p.id, "position": p.position, "velocity": p.velocity}))
            .collect();
        expected.insert(("/particles".into(), record.step), json!([record.time, {"bodies": bodies}]));
    }
    for record in &log.obstacles {
        let bodies: Vec<Value> = record
            .obstacles
            .iter()
            .map(|o| json!({"id": o.id, "position": o.position, "velocity": o.velocity, "quaternion": o.quaternion}))
            .collect();
        expected.insert(("/obstacles".into(), record.step), json!([record.time, {"bodies": bodies}]));
    }
    for (name, records) in &log.fields {
        for record in records {
            let values = json!({"u": picked(&record.u), "w": picked(&record.w), "p": picked(&record.p)});
            expected.insert((format!("/fields/{name}"), record.step), json!([record.time, values]));
        }
    }
    let steps: Vec<u64> = log.particles.iter().map(|r| r.step).collect();
    let fields: Vec<usize> = log.fields.values().map(Vec::len).collect();
    assert!(steps == [5, 10, 15, 20] && fields == [2], "steps {steps:?}, field records {fields:?}");

    let mut seen: BTreeMap<(String, u64), Value> = BTreeMap::new();
    let mut foxglove = 0;
    for segment in &log.segments {
        // Counts per channel of this segment, from squirm's reader.
        let mut counts: BTreeMap<String, usize> = BTreeMap::new();
        let mut messages = 0;
        for line in python("dump_values.py", &segment.path, &[]).lines() {
            let message: Value = serde_json::from_str(line).expect("one JSON object a line");
            let topic = message["topic"].as_str().unwrap().to_string();
            *counts.entry(topic.clone()).or_default() += 1;
            messages += 1;
            if topic.starts_with("/foxglove") {
                foxglove += 1;
                continue;
            }
            let step = message["step"].as_u64().unwrap();
            let previous = seen.insert((topic.clone(), step), json!([message["time"], message["values"]]));
            assert!(previous.is_none(), "{topic} step {step} logged twice");
        }
        let expectations: Vec<String> = counts.iter().map(|(topic, count)| format!("{topic}={count}")).collect();
        let mut arguments = Vec::new();
        for expectation in expectations {
            arguments.push("--expect".to_string());
            arguments.push(expectation);
        }
        let checked = python("check_mcap.py", &segment.path, &arguments);
        assert!(checked.contains("ok: "), "{checked}");
        assert!(messages > 0, "{}: no messages", segment.path.display());
    }
    assert!(foxglove > 0, "the Foxglove channels were read too");
    assert_eq!(seen.len(), expected.len(), "Python and squirm read different sets of messages");
    for (key, value) in &expected {
        assert_eq!(seen.get(key), Some(value), "{key:?}: Python and squirm decode different values");
    }
}
