//! The Python interpreter of the tests' independent readers: a virtual environment under
//! `target/` holding exactly `tests/python_env/requirements.txt`, created on first use, so
//! `cargo test --release` on a fresh machine needs nothing installed by hand but Python 3 and
//! access to PyPI. The environment's folder is named for the blake3 of the requirements, so
//! changing them builds a new one; it is built in a temporary folder and renamed into place,
//! so two test processes never see a half-built environment.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

const REQUIREMENTS: &str = include_str!("requirements.txt");

/// The environment's `python`, building the environment if it does not exist yet. Panics with
/// what to do when Python 3 or PyPI is not reachable (a test that needs the readers must fail,
/// never skip).
pub fn python() -> PathBuf {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(build).clone()
}

fn build() -> PathBuf {
    let digest = blake3::hash(REQUIREMENTS.as_bytes()).to_hex();
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-env");
    let home = root.join(&digest[..16]);
    let interpreter = home.join("bin").join("python");
    if interpreter.exists() {
        return interpreter;
    }
    std::fs::create_dir_all(&root).expect("create target/tmp/python-env");
    let staging = root.join(format!("building-{}-{}", &digest[..16], std::process::id()));
    let _ = std::fs::remove_dir_all(&staging);
    run(Command::new("python3").args(["-m", "venv"]).arg(&staging), "python3 -m venv (install Python 3 with venv)");
    let requirements = staging.join("requirements.txt");
    std::fs::write(&requirements, REQUIREMENTS).expect("write requirements");
    run(
        Command::new(staging.join("bin").join("python"))
            .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "-r"])
            .arg(&requirements),
        "pip install -r tests/python_env/requirements.txt (needs access to PyPI)",
    );
    // A venv records its own path in its scripts, but `bin/python` works from anywhere: keep
    // the staging folder as the environment when another process won the rename.
    match std::fs::rename(&staging, &home) {
        Ok(()) => interpreter,
        Err(_) if interpreter.exists() => {
            let _ = std::fs::remove_dir_all(&staging);
            interpreter
        }
        Err(error) => panic!("cannot move the Python environment into {}: {error}", home.display()),
    }
}

fn run(command: &mut Command, what: &str) {
    let output = command.output().unwrap_or_else(|error| panic!("cannot run {what}: {error}"));
    assert!(
        output.status.success(),
        "{what} failed ({}):\n{}{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}
