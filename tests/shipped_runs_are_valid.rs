//! Every configuration shipped in `runs/` (the quick start, the paper's cases, the regression
//! and validation cases) parses, validates and places its bodies, so a user's first run of any
//! of them does not fail on the file; and the embedded quick start is the same text as
//! `runs/quickstart.toml`; and each survives the round trip through `Config::to_toml` (what
//! `run.toml` holds, read back by `resume`) unchanged (checked against a hand mutation, reverted:
//! `squirmers.random.seed` left out of the written TOML fails on runs/paper/cylinder_phi12.toml).

mod common;

use common::repo_path;
use squirm::config::{Config, QUICKSTART_TOML};
use squirm::particles::placement::initial_bodies;

fn toml_files(dir: &std::path::Path, found: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            toml_files(&path, found);
        } else if path.extension().is_some_and(|e| e == "toml") {
            found.push(path);
        }
    }
}

#[test]
fn every_shipped_configuration_is_valid() {
    for path in shipped() {
        let text = std::fs::read_to_string(&path).unwrap();
        let config = Config::from_toml_with_overrides(&text, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        initial_bodies(&config).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

/// Every shipped `.toml` under `runs/`.
fn shipped() -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    toml_files(&repo_path("runs"), &mut files);
    files.sort();
    assert!(files.len() >= 10, "expected the shipped cases, found {files:?}");
    files
}

#[test]
fn every_shipped_configuration_survives_to_toml_and_back() {
    for path in shipped() {
        let text = std::fs::read_to_string(&path).unwrap();
        let config = Config::from_toml_with_overrides(&text, &[]).unwrap();
        let written = config.to_toml();
        let read_back = Config::from_toml_with_overrides(&written, &[])
            .unwrap_or_else(|e| panic!("{}: to_toml wrote a file that does not parse: {e}\n{written}", path.display()));
        assert_eq!(read_back, config, "{}: changed in the round trip through\n{written}", path.display());
        assert_eq!(read_back.to_toml(), written, "{}: to_toml is not stable", path.display());
    }
}

#[test]
fn the_embedded_quick_start_is_runs_quickstart_toml() {
    assert_eq!(std::fs::read_to_string(repo_path("runs/quickstart.toml")).unwrap(), QUICKSTART_TOML);
}
