//! Regression: `squirm info` reported 0 squirmers for a run whose squirmers are placed by
//! `squirmers.random.area_fraction` (and `--json` gave no count at all). A monolayer at area
//! fraction 0.1 of a 32 x 32 box holds round(0.1 * 1024 / pi) = 33 squirmers of radius 1.

mod common;

use common::cli::{squirm, stderr};

const CASE: &str = r#"
[domain]
length = [32.0, 32.0, 8.0]
cells = [64, 64, 16]
boundary = ["periodic", "periodic", "wall"]
[time]
steps = 1
[squirmers]
confine = "monolayer"
[squirmers.random]
area_fraction = 0.1
seed = 3
[output]
log_every = 1
"#;

#[test]
fn info_counts_squirmers_placed_by_area_fraction() {
    let dir = common::Scratch::new("info", "area_fraction");
    std::fs::create_dir_all(&*dir).unwrap();
    let case = dir.join("case.toml");
    std::fs::write(&case, CASE).unwrap();
    let out = dir.join("run");
    let run = squirm(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(run.status.success(), "{}", stderr(&run));

    let text = squirm(&["info", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&text.stdout).into_owned();
    assert!(text.contains("squirmers 33 "), "{text}");
    let json = squirm(&["info", out.to_str().unwrap(), "--json"]);
    let value: serde_json::Value = serde_json::from_slice(&json.stdout).expect("info --json is JSON");
    assert_eq!(value["squirmers"], 33, "{value}");
    let log = squirm::log::read_run_log(&out).expect("the log reads");
    assert_eq!(log.particles[0].particles.len(), 33, "the run placed what info reports");
}
