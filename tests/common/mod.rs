//! Helpers shared by the integration tests: load a case from `runs/`, step it on a pool of a
//! given size, compare states part by part, and (for the validation tests) average a measured
//! quantity over the last window of a run, reporting how much it still changed.
#![allow(dead_code)]

pub mod cli;

use std::path::{Path, PathBuf};

use squirm::config::Config;
use squirm::log::PayloadHash;
use squirm::simulation::Simulation;
use squirm::simulation::outputs::OutputSchedule;
use squirm::simulation::serialize::state_parts;

use squirm::checkpoint::state_hash_of;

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

/// Step to `steps`, handing `payloads` what the output schedule writes after each step (what
/// the binary's log would hold). Returns the state hash.
pub fn run_and_hash(simulation: &mut Simulation, steps: u64, payloads: &mut PayloadHash) -> String {
    let schedule = OutputSchedule::new(&simulation.config);
    while simulation.state.step < steps {
        simulation.step().expect("no blow-up");
        let Ok(()) = schedule.write_due(simulation, payloads);
    }
    state_hash_of(&simulation.state)
}

/// Panics naming the first state part that differs.
pub fn assert_same_state(a: &Simulation, b: &Simulation) {
    for ((name, x), (_, y)) in state_parts(&a.state).iter().zip(state_parts(&b.state).iter()) {
        assert!(x == y, "state part `{name}` differs: {} vs {}", blake3::hash(x).to_hex(), blake3::hash(y).to_hex());
    }
}

/// A simulation of `runs/validation/<file>` with `KEY=VALUE` overrides.
pub fn simulation(file: &str, overrides: &[String]) -> Simulation {
    let path = format!("{}/runs/validation/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let config = Config::from_toml_with_overrides(&text, overrides).unwrap_or_else(|e| panic!("{path}: {e}"));
    Simulation::new(&config).expect("a valid configuration builds")
}

/// Mean of the last `fraction` of `values` and its change from the window before it.
pub struct Steady {
    pub mean: f64,
    pub change: f64,
}

pub fn steady(values: &[f64], fraction: f64) -> Steady {
    let n = values.len();
    let window = ((n as f64 * fraction) as usize).max(1);
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let last = mean(&values[n - window..]);
    let before = mean(&values[n - 2 * window..n - window]);
    Steady { mean: last, change: last - before }
}

/// Run `steps` steps and record `measure` after each.
pub fn record(simulation: &mut Simulation, steps: u64, measure: impl Fn(&Simulation) -> f64) -> Vec<f64> {
    (0..steps)
        .map(|_| {
            simulation.step().expect("the run stays healthy");
            measure(simulation)
        })
        .collect()
}

/// Swimming speed U.e of squirmer 0.
pub fn swimming_speed(simulation: &Simulation) -> f64 {
    let body = simulation.squirmers().next().expect("one squirmer");
    let e = body.orientation();
    let u = body.rigid.velocity;
    u[0] * e[0] + u[1] * e[1] + u[2] * e[2]
}

/// Measured periodic-image correction of the swimming speed: U(L) = U_inf (1 - C V/L^3) with
/// C = 1.21 at a/dx = 4 (boxes 4, 6, 8, 12: the fit from L = 4 and 8 predicts L = 6 and 12 to
/// 0.05%) and 1.04-1.12 at a/dx = 8 (boxes 4 and 8, beta 3 to -3); V = 4 pi a^3 / 3. About 7%
/// in a box of 4 radii.
pub const IMAGE_COEFFICIENT: f64 = 1.1;

/// U/U0 extrapolated to an infinite box from one box of side `length`.
pub fn unbounded(speed: f64, length: f64) -> f64 {
    speed / (1.0 - IMAGE_COEFFICIENT * 4.0 / 3.0 * std::f64::consts::PI / length.powi(3))
}

/// Sangani & Acrivos (1982) series for the drag of a simple-cubic array, K(chi), chi = 2a/L
/// (REFERENCES.md; good to 0.1% up to phi = 0.216).
pub fn sangani_acrivos(chi: f64) -> f64 {
    const ALPHA: [f64; 31] = [
        1.000000, 1.418649, 2.012564, 2.331523, 2.564809, 2.584787, 2.873609, 3.340163, 3.536763, 3.504092, 3.253622,
        2.689757, 2.037769, 1.809341, 1.877347, 1.534685, 0.9034708, 0.2857896, -0.5512626, -1.278724, 1.013350,
        5.492491, 4.615388, -0.5736023, -2.865924, -4.709215, -6.870076, 0.1455304, 12.51891, 9.742811, -5.566269,
    ];
    ALPHA.iter().rev().fold(0.0, |sum, alpha| sum * chi + alpha)
}

/// A scratch folder under the system temp directory, created empty and removed when dropped
/// (also when the test fails), so test runs leave nothing behind.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(prefix: &str, name: &str) -> Self {
        let path = std::env::temp_dir().join(format!("squirm-{prefix}-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        Scratch(path)
    }
}

impl std::ops::Deref for Scratch {
    type Target = PathBuf;
    fn deref(&self) -> &PathBuf {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Poll `condition` every 10 ms until it holds; panics naming `what` after `timeout`.
pub fn wait_for(what: &str, timeout: std::time::Duration, mut condition: impl FnMut() -> bool) {
    let start = std::time::Instant::now();
    while !condition() {
        assert!(start.elapsed() < timeout, "timed out after {timeout:?} waiting for {what}");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}
