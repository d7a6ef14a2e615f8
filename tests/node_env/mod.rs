//! The Node packages of the tests' independent validators: `tests/node_env/package.json` and
//! its lock file installed with `npm ci` under `target/` on first use, so `cargo test --release`
//! on a fresh machine needs nothing installed by hand but Node and npm (20 or later) and access
//! to the npm registry. As for `tests/python_env`, the folder is named for the blake3 of the
//! package files and built in a temporary folder renamed into place.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

const PACKAGE: &str = include_str!("package.json");
const LOCK: &str = include_str!("package-lock.json");

/// A `node` command that resolves `require` from the installed packages, installing them if
/// they are not there yet. Panics with what to do when Node, npm or the registry is not
/// reachable (a test that needs the validators must fail, never skip).
pub fn node() -> Command {
    static MODULES: OnceLock<PathBuf> = OnceLock::new();
    let modules = MODULES.get_or_init(build);
    let mut command = Command::new("node");
    command.env("NODE_PATH", modules);
    command
}

fn build() -> PathBuf {
    let digest = blake3::hash(format!("{PACKAGE}\0{LOCK}").as_bytes()).to_hex();
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("node-env");
    let home = root.join(&digest[..16]);
    let modules = home.join("node_modules");
    if modules.exists() {
        return modules;
    }
    std::fs::create_dir_all(&root).expect("create target/tmp/node-env");
    let staging = root.join(format!("building-{}-{}", &digest[..16], std::process::id()));
    let _ = std::fs::remove_dir_all(&staging);
    std::fs::create_dir_all(&staging).expect("create the staging folder");
    std::fs::write(staging.join("package.json"), PACKAGE).expect("write package.json");
    std::fs::write(staging.join("package-lock.json"), LOCK).expect("write package-lock.json");
    let output = Command::new("npm")
        .args(["ci", "--no-audit", "--no-fund", "--silent"])
        .current_dir(&staging)
        .output()
        .unwrap_or_else(|error| panic!("cannot run npm (install Node 20 and npm): {error}"));
    assert!(
        output.status.success(),
        "npm ci of tests/node_env failed (needs access to the npm registry) ({}):\n{}{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    match std::fs::rename(&staging, &home) {
        Ok(()) => modules,
        Err(_) if modules.exists() => {
            let _ = std::fs::remove_dir_all(&staging);
            modules
        }
        Err(error) => panic!("cannot move the Node packages into {}: {error}", home.display()),
    }
}
