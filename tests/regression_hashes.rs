//! Bitwise regression: each case of `runs/regression/` run to its configured end must give the
//! golden state hash (`checkpoint::state_hash`) and the golden hash of its log payloads
//! (`log::PayloadHash`) in `runs/regression/golden.json`; and the binary, run on each case,
//! must write a log whose payload hash, read back, and a last checkpoint whose state hash, as
//! `squirm hash` prints it, are those golden numbers. A deliberate numerical change re-blesses them with
//! `SQUIRM_BLESS=1 cargo test --release --test regression_hashes` (say why in the commit).
//! The hashes depend on the source, the FFT kernel (`spectral::batched_fft`, the same bits on
//! every x86-64 machine), the target (x86-64) and the crate versions in Cargo.lock.

mod common;

use std::collections::BTreeMap;

use common::cli::{scratch, squirm, stderr};
use common::{load_case, repo_path, run_and_hash};
use squirm::log::{PayloadHash, read_run_log};
use squirm::simulation::Simulation;

/// (golden name, case file in runs/regression, overrides): the four cases with the implicit
/// coupling (the default), and the two with bodies in the paper's explicit scheme.
const CASES: [(&str, &str, &[&str]); 6] = [
    ("monolayer_wedge", "monolayer_wedge", &[]),
    ("monolayer_periodic", "monolayer_periodic", &[]),
    ("free_3d_far_field", "free_3d_far_field", &[]),
    ("taylor_green_periodic", "taylor_green_periodic", &[]),
    ("monolayer_wedge_explicit", "monolayer_wedge", &["forcing.coupling=\"explicit\""]),
    ("free_3d_far_field_explicit", "free_3d_far_field", &["forcing.coupling=\"explicit\""]),
];

fn golden() -> BTreeMap<String, BTreeMap<String, String>> {
    let text = std::fs::read_to_string(repo_path("runs/regression/golden.json")).expect("runs/regression/golden.json");
    serde_json::from_str(&text).unwrap()
}

#[test]
fn regression_cases_match_golden_hashes() {
    let golden_path = repo_path("runs/regression/golden.json");
    let mut measured = BTreeMap::new();
    for (case, file, overrides) in CASES {
        let config = load_case(&format!("runs/regression/{file}.toml"), overrides);
        let mut simulation = Simulation::new(&config).unwrap();
        let mut payloads = PayloadHash::new();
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
    let golden = golden();
    for (case, values) in &measured {
        let expected = golden.get(case).unwrap_or_else(|| panic!("no golden entry for {case}: re-bless"));
        for (key, value) in values {
            assert_eq!(expected.get(key), Some(value), "{case}: {key} changed (re-bless only for a deliberate change)");
        }
    }
}

#[test]
fn the_binary_writes_the_golden_log_and_state() {
    let golden = golden();
    for (case, file, overrides) in CASES {
        let out = scratch("regression", case);
        let case_file = repo_path(&format!("runs/regression/{file}.toml"));
        let mut args = vec!["run", case_file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
        for assignment in overrides {
            args.extend(["--set", assignment]);
        }
        let run = squirm(&args);
        assert!(run.status.success(), "{case}: {}", stderr(&run));
        let expected = &golden[case];
        let log = read_run_log(&out).expect("the log reads back");
        assert_eq!(
            PayloadHash::of_log(&log).to_hex().to_string(),
            expected["payload_hash"],
            "{case}: the log the binary wrote is not the golden log"
        );
        let hash = squirm(&["hash", out.to_str().unwrap()]);
        let printed = String::from_utf8_lossy(&hash.stdout).into_owned();
        let state = printed.split_whitespace().next().unwrap_or_default();
        assert_eq!(state, expected["state_hash"], "{case}: `squirm hash` printed {printed}");
        std::fs::remove_dir_all(&out).unwrap();
    }
}
