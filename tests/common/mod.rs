//! Helpers shared by the validation tests: build a run from a configuration file under
//! `runs/validation/` with `--set`-style overrides, step it, and average a measured quantity
//! over the last window of the run, reporting how much it still changed.

#![allow(dead_code)]

use squirm::config::Config;
use squirm::simulation::Simulation;

/// A simulation of `runs/validation/<file>` with `KEY=VALUE` overrides.
pub fn simulation(file: &str, overrides: &[String]) -> Simulation {
    let path = format!("{}/runs/validation/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let config = Config::from_toml_with_overrides(&text, overrides)
        .unwrap_or_else(|e| panic!("{path}: {e}"));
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
    Steady {
        mean: last,
        change: last - before,
    }
}

/// Run `steps` steps and record `measure` after each.
pub fn record(
    simulation: &mut Simulation,
    steps: u64,
    measure: impl Fn(&Simulation) -> f64,
) -> Vec<f64> {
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

/// Sangani & Acrivos (1982) series for the drag of a simple-cubic array, K(chi), chi = 2a/L
/// (REFERENCES.md; good to 0.1% up to phi = 0.216).
pub fn sangani_acrivos(chi: f64) -> f64 {
    const ALPHA: [f64; 31] = [
        1.000000, 1.418649, 2.012564, 2.331523, 2.564809, 2.584787, 2.873609, 3.340163, 3.536763,
        3.504092, 3.253622, 2.689757, 2.037769, 1.809341, 1.877347, 1.534685, 0.9034708, 0.2857896,
        -0.5512626, -1.278724, 1.013350, 5.492491, 4.615388, -0.5736023, -2.865924, -4.709215,
        -6.870076, 0.1455304, 12.51891, 9.742811, -5.566269,
    ];
    ALPHA.iter().rev().fold(0.0, |sum, alpha| sum * chi + alpha)
}
