//! Helpers shared by the integration tests: load a case from `runs/`, step it on a pool of a
//! given size, and compare states part by part.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use squirm::config::Config;
use squirm::simulation::Simulation;
use squirm::simulation::observe;
use squirm::simulation::serialize::{state_hash, state_parts};

pub fn repo_path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

pub fn load_case(relative: &str, overrides: &[&str]) -> Config {
    let text = std::fs::read_to_string(repo_path(relative)).expect("case file");
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Config::from_toml_with_overrides(&text, &overrides).expect("valid case")
}

/// Run `f` on a private rayon pool of `threads` workers.
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool").install(f)
}

/// Hash of everything the logs would carry at a step: the JSON payloads of the records.
pub fn payload_digest(simulation: &Simulation, hasher: &mut blake3::Hasher) {
    hasher.update(&serde_json::to_vec(&observe::diagnostics(simulation)).unwrap());
    hasher.update(&serde_json::to_vec(&observe::particles(simulation)).unwrap());
    hasher.update(&serde_json::to_vec(&observe::obstacles(simulation)).unwrap());
    for plane in observe::field_planes(simulation) {
        hasher.update(&serde_json::to_vec(&plane).unwrap());
    }
}

/// Step to `steps`, hashing the payloads at the logging cadence. Returns (state hash, payload hash).
pub fn run_and_hash(simulation: &mut Simulation, steps: u64, payloads: &mut blake3::Hasher) -> String {
    while simulation.state.step < steps {
        simulation.step().expect("no blow-up");
        if simulation.state.step.is_multiple_of(simulation.config.output.log_every) {
            payload_digest(simulation, payloads);
        }
    }
    state_hash_of(simulation)
}

pub fn state_hash_of(simulation: &Simulation) -> String {
    let parts = state_parts(&simulation.state);
    state_hash(parts.iter().map(|(n, b)| (*n, b.as_slice()))).to_hex().to_string()
}

/// Panics naming the first state part that differs.
pub fn assert_same_state(a: &Simulation, b: &Simulation) {
    for ((name, x), (_, y)) in state_parts(&a.state).iter().zip(state_parts(&b.state).iter()) {
        assert!(x == y, "state part `{name}` differs: {} vs {}", blake3::hash(x).to_hex(), blake3::hash(y).to_hex());
    }
}
