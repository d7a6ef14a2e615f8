//! Where two runs part (`squirm diff`): two run folders, two checkpoints or two log segments,
//! compared configuration first, then the logs step by step and channel by channel, then the
//! newest checkpoint both runs hold, part by part. Numbers agree bitwise, or within a relative
//! tolerance of their quantity's scale (`compare`), for runs from another platform or compiler.
//!
//! Everything is read with the readers the rest of squirm uses (the tolerant log reader of
//! replay, the verifying checkpoint reader); nothing is written. The library never prints: the
//! [`Report`] goes to the command, which formats it.

pub mod checkpoint;
pub mod compare;
pub mod config;
pub mod log;

use std::path::{Path, PathBuf};

use serde::Serialize;

pub use checkpoint::{CheckpointDiff, PartDiff};
pub use compare::{Instance, QuantitySummary, Site, Tolerance, Value};
pub use config::KeyDiff;
pub use log::{ChannelDiff, FirstDifference, LogDiff, StepSet};

use crate::checkpoint as checkpoint_file;

/// Why a comparison could not be made.
#[derive(Debug, thiserror::Error)]
pub enum DiffError {
    /// A path is missing, of the wrong kind, or the two are of different kinds: bad usage.
    #[error("{0}")]
    Usage(String),
    /// A file is unreadable or corrupt (the message names it).
    #[error("{0}")]
    Unreadable(String),
}

/// What is being compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InputKind {
    RunFolder,
    Checkpoint,
    LogSegment,
}

impl InputKind {
    /// What a path is: a folder holding `run.toml`, a `.ckpt` file or a `.mcap` file.
    pub fn of(path: &Path) -> Result<InputKind, DiffError> {
        let usage = |what: &str| DiffError::Usage(format!("{}: {what}", path.display()));
        if path.is_dir() {
            return if path.join("run.toml").is_file() {
                Ok(InputKind::RunFolder)
            } else {
                Err(usage("not a run folder (no run.toml)"))
            };
        }
        if !path.exists() {
            return Err(usage("no such file or folder"));
        }
        match path.extension().and_then(|e| e.to_str()) {
            Some("ckpt") => Ok(InputKind::Checkpoint),
            Some("mcap") => Ok(InputKind::LogSegment),
            _ => Err(usage("neither a run folder, a .ckpt checkpoint nor a .mcap log segment")),
        }
    }

    fn name(self) -> &'static str {
        match self {
            InputKind::RunFolder => "a run folder",
            InputKind::Checkpoint => "a checkpoint",
            InputKind::LogSegment => "a log segment",
        }
    }
}

/// Checkpoint steps of two run folders. Which steps a run keeps depends on its history (an
/// interruption writes one, pruning drops old ones), not on its result, so steps held by one
/// run only are listed but are no difference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckpointSteps {
    pub only_in_a: Vec<u64>,
    pub only_in_b: Vec<u64>,
    /// The newest step both hold whose two checkpoints verify.
    pub compared: Option<u64>,
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The paths as given (lossy for a name that is not UTF-8, so that JSON can hold it).
    pub a: String,
    pub b: String,
    pub kind: InputKind,
    /// The relative tolerance; absent for a bitwise comparison.
    pub tolerance: Option<f64>,
    /// Keys of the resolved configurations that differ (run folders).
    pub config: Vec<KeyDiff>,
    /// The configuration hashes of two checkpoints, when they differ.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub config_hashes: Option<[String; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log: Option<LogDiff>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint_steps: Option<CheckpointSteps>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint: Option<CheckpointDiff>,
    /// What the readers skipped (a torn segment's tail, a checkpoint that does not verify).
    pub warnings: Vec<String>,
}

impl Report {
    /// Do the two differ beyond the tolerance anywhere?
    pub fn differs(&self) -> bool {
        self.config.iter().any(|key| !key.within_tolerance)
            || self.config_hashes.is_some()
            || self.log.as_ref().is_some_and(LogDiff::differs)
            || self.checkpoint.as_ref().is_some_and(CheckpointDiff::differs)
    }
}

/// Compare `a` and `b`, which must be of the same kind.
pub fn diff(a: &Path, b: &Path, tolerance: Tolerance) -> Result<Report, DiffError> {
    let kind = InputKind::of(a)?;
    let kind_b = InputKind::of(b)?;
    if kind != kind_b {
        return Err(DiffError::Usage(format!(
            "{} is {} but {} is {}; compare two of the same kind",
            a.display(),
            kind.name(),
            b.display(),
            kind_b.name()
        )));
    }
    let mut report = Report {
        a: a.display().to_string(),
        b: b.display().to_string(),
        kind,
        tolerance: tolerance.value(),
        config: Vec::new(),
        config_hashes: None,
        log: None,
        checkpoint_steps: None,
        checkpoint: None,
        warnings: Vec::new(),
    };
    match kind {
        InputKind::RunFolder => {
            let (config_a, config_b) = (read_config(a)?, read_config(b)?);
            report.config = config::compare_configs(&config_a, &config_b, tolerance);
            let (log_a, log_b) = rayon::join(|| crate::log::read_run_log(a), || crate::log::read_run_log(b));
            let volume = Some(box_volume(&config_a)).filter(|volume| *volume == box_volume(&config_b)).flatten();
            compare_logs(&mut report, log_a, log_b, tolerance, volume)?;
            let obstacles =
                Some(obstacle_count(&config_a)).filter(|count| *count == obstacle_count(&config_b)).flatten();
            compare_newest_common_checkpoint(&mut report, a, b, tolerance, obstacles)?;
        }
        InputKind::LogSegment => {
            let read = |path: &Path| crate::log::read_segments(&[path.to_path_buf()]);
            let (log_a, log_b) = rayon::join(|| read(a), || read(b));
            compare_logs(&mut report, log_a, log_b, tolerance, None)?;
        }
        InputKind::Checkpoint => {
            let (checkpoint_a, checkpoint_b) = rayon::join(|| checkpoint_file::read(a), || checkpoint_file::read(b));
            let unreadable = |e: checkpoint_file::CheckpointError| DiffError::Unreadable(e.to_string());
            let (checkpoint_a, checkpoint_b) = (checkpoint_a.map_err(unreadable)?, checkpoint_b.map_err(unreadable)?);
            if checkpoint_a.header.config_hash != checkpoint_b.header.config_hash {
                report.config_hashes =
                    Some([checkpoint_a.header.config_hash.clone(), checkpoint_b.header.config_hash.clone()]);
            }
            // A checkpoint in its run folder (DIR/checkpoints/) has the configuration beside it.
            let beside = |path: &Path| {
                let run_dir = path.parent()?.parent()?;
                obstacle_count(&read_config(run_dir).ok()?)
            };
            let obstacles = Some(beside(a)).filter(|count| *count == beside(b)).flatten();
            report.checkpoint =
                Some(checkpoint::compare_checkpoints(&checkpoint_a, &checkpoint_b, tolerance, obstacles)?);
        }
    }
    Ok(report)
}

fn read_config(run_dir: &Path) -> Result<toml::Table, DiffError> {
    let path = run_dir.join("run.toml");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| DiffError::Unreadable(format!("{}: cannot read ({e})", path.display())))?;
    text.parse().map_err(|e: toml::de::Error| {
        DiffError::Unreadable(format!("{}: not TOML ({})", path.display(), one_line(e.message())))
    })
}

/// Lx Ly Lz of a resolved configuration.
fn box_volume(config: &toml::Table) -> Option<f64> {
    let length = config.get("domain")?.get("length")?.as_array()?;
    length.iter().map(|value| value.as_float().or_else(|| value.as_integer().map(|n| n as f64))).product()
}

/// The number of `[[obstacles]]` of a resolved configuration.
fn obstacle_count(config: &toml::Table) -> Option<usize> {
    match config.get("obstacles") {
        None => Some(0),
        Some(obstacles) => obstacles.as_array().map(Vec::len),
    }
}

fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn compare_logs(
    report: &mut Report,
    a: Result<crate::log::RunLog, crate::log::LogError>,
    b: Result<crate::log::RunLog, crate::log::LogError>,
    tolerance: Tolerance,
    box_volume: Option<f64>,
) -> Result<(), DiffError> {
    let unreadable = |e: crate::log::LogError| DiffError::Unreadable(e.to_string());
    let (a, b) = (a.map_err(unreadable)?, b.map_err(unreadable)?);
    report.warnings.extend(a.warnings.iter().chain(&b.warnings).cloned());
    report.log = Some(log::compare_logs(&a, &b, tolerance, box_volume));
    Ok(())
}

fn compare_newest_common_checkpoint(
    report: &mut Report,
    a: &Path,
    b: &Path,
    tolerance: Tolerance,
    obstacles: Option<usize>,
) -> Result<(), DiffError> {
    let listed = |dir: &Path| checkpoint_file::list(&dir.join("checkpoints"));
    let (in_a, in_b) = (listed(a), listed(b));
    let has = |list: &[(u64, PathBuf)], step: u64| list.iter().any(|(s, _)| *s == step);
    let mut steps = CheckpointSteps {
        only_in_a: in_a.iter().map(|(s, _)| *s).filter(|s| !has(&in_b, *s)).rev().collect(),
        only_in_b: in_b.iter().map(|(s, _)| *s).filter(|s| !has(&in_a, *s)).rev().collect(),
        compared: None,
    };
    // Newest first: the first common step whose two files verify is compared.
    for (step, path_a) in &in_a {
        let Some((_, path_b)) = in_b.iter().find(|(s, _)| s == step) else { continue };
        let (read_a, read_b) = rayon::join(|| checkpoint_file::read(path_a), || checkpoint_file::read(path_b));
        match (read_a, read_b) {
            (Ok(checkpoint_a), Ok(checkpoint_b)) => {
                report.checkpoint =
                    Some(checkpoint::compare_checkpoints(&checkpoint_a, &checkpoint_b, tolerance, obstacles)?);
                steps.compared = Some(*step);
                break;
            }
            (read_a, read_b) => {
                for error in [read_a.err(), read_b.err()].into_iter().flatten() {
                    report.warnings.push(format!("skipping {error}"));
                }
            }
        }
    }
    report.checkpoint_steps = Some(steps);
    Ok(())
}
