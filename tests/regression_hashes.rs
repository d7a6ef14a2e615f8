//! Bitwise regression: each case of `runs/regression/` run to its configured end must give the
//! golden state hash and the golden hash of its decoded log payloads in
//! `runs/regression/golden.json`. A deliberate numerical change re-blesses them with
//! `SQUIRM_BLESS=1 cargo test --release --test regression_hashes` (say why in the commit).
//! The hashes depend on the source, the pinned FFT kernels (rustfft's scalar planner), the target
//! (x86-64) and the crate versions in Cargo.lock.

mod common;

use std::collections::BTreeMap;

use common::{load_case, repo_path, run_and_hash};
use squirm::simulation::Simulation;

/// (golden name, case file in runs/regression, overrides): the three cases, and the dense
/// monolayer with the implicit coupling.
const CASES: [(&str, &str, &[&str]); 4] = [
    ("monolayer_wedge", "monolayer_wedge", &[]),
    ("free_3d_far_field", "free_3d_far_field", &[]),
    ("taylor_green_periodic", "taylor_green_periodic", &[]),
    ("monolayer_wedge_implicit", "monolayer_wedge", &["forcing.coupling=\"implicit\"", "forcing.max_iterations=3"]),
];

#[test]
fn regression_cases_match_golden_hashes() {
    let golden_path = repo_path("runs/regression/golden.json");
    let mut measured = BTreeMap::new();
    for (case, file, overrides) in CASES {
        let config = load_case(&format!("runs/regression/{file}.toml"), overrides);
        let mut simulation = Simulation::new(&config).unwrap();
        let mut payloads = blake3::Hasher::new();
        let state = run_and_hash(&mut simulation, config.time.steps, &mut payloads);
        measured.insert(
            case.to_string(),
            BTreeMap::from([
                ("step".to_string(), config.time.steps.to_string()),
                ("state_hash".to_string(), state),
                ("payload_hash".to_string(), payloads.finalize().to_hex().to_string()),
            ]),
        );
    }
    if std::env::var_os("SQUIRM_BLESS").is_some() {
        std::fs::write(&golden_path, serde_json::to_string_pretty(&measured).unwrap() + "\n").unwrap();
        return;
    }
    let golden: BTreeMap<String, BTreeMap<String, String>> =
        serde_json::from_str(&std::fs::read_to_string(&golden_path).expect("runs/regression/golden.json")).unwrap();
    for (case, values) in &measured {
        let expected = golden.get(case).unwrap_or_else(|| panic!("no golden entry for {case}: re-bless"));
        for (key, value) in values {
            assert_eq!(expected.get(key), Some(value), "{case}: {key} changed (re-bless only for a deliberate change)");
        }
    }
}
