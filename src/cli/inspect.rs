//! `verify`, `hash` and `info`: read-only looks at checkpoints, log segments and run folders.

use std::path::Path;

use serde::Serialize;

use crate::checkpoint::{self, CheckpointError};
use crate::log::segment_paths;
use crate::log::verify_segment;
use crate::log::{describe_log, describe_segment};
use crate::log::{last_logged_step, log_gaps, read_run_log};

use super::run_folder::{LockState, lock_state};
use super::{CliError, newest_valid_checkpoint};

fn is_extension(path: &Path, extension: &str) -> bool {
    path.extension().is_some_and(|e| e == extension)
}

/// `squirm verify PATH`: one `error:` line per fault, exit 1 when there is any.
pub fn verify(path: &Path) -> Result<(), CliError> {
    let mut faults = Vec::new();
    let mut checked = 0;
    if path.is_dir() {
        let run_toml = path.join("run.toml");
        let config = match std::fs::read_to_string(&run_toml) {
            Ok(text) => crate::config::Config::from_toml_with_overrides(&text, &[])
                .map_err(|e| faults.push(format!("{}: {e}", run_toml.display())))
                .ok(),
            Err(e) => {
                faults.push(format!("{}: cannot read ({e})", run_toml.display()));
                None
            }
        };
        let mut newest_checkpoint = 0;
        let live = match lock_state(path) {
            LockState::Held(pid) => Some(pid),
            LockState::Free => None,
        };
        for (_, checkpoint_path) in checkpoint::list(&path.join("checkpoints")) {
            match checkpoint::read(&checkpoint_path) {
                // A live run prunes old checkpoints: one gone since the listing was not damaged.
                Err(CheckpointError::Io { source, .. })
                    if live.is_some() && source.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => {
                    checked += 1;
                    faults.push(e.to_string());
                }
                Ok(loaded) => {
                    checked += 1;
                    newest_checkpoint = newest_checkpoint.max(loaded.header.step);
                }
            }
        }
        match segment_paths(path) {
            Ok(mut segments) => {
                // The newest segment of a live run is still being written: it has no summary yet,
                // and that is not damage.
                if let Some(pid) = live
                    && let Some((_, open)) = segments.pop()
                {
                    let holder = pid.map_or("another process".to_string(), |pid| format!("process {pid}"));
                    println!(
                        "in progress: {} is being written by {holder}; {} is open and not checked",
                        path.display(),
                        open.display()
                    );
                }
                for (_, segment) in segments {
                    checked += 1;
                    if let Err(e) = verify_segment(&segment) {
                        faults.push(e.to_string());
                    }
                }
            }
            Err(e) => faults.push(e.to_string()),
        }
        // A live run's open segment is not read, so its steps would count as missing.
        if let Some(config) = &config
            && live.is_none()
            && faults.is_empty()
        {
            faults.extend(completeness_faults(path, config, newest_checkpoint));
        }
    } else if is_extension(path, "mcap") {
        checked += 1;
        if let Err(e) = verify_segment(path) {
            faults.push(e.to_string());
        }
    } else {
        checked += 1;
        if let Err(e) = checkpoint::read(path) {
            faults.push(e.to_string());
        }
    }
    if faults.is_empty() {
        println!("ok: {} ({checked} files verified)", path.display());
        Ok(())
    } else {
        let last = faults.pop().expect("at least one fault");
        for fault in faults {
            eprintln!("error: {fault}");
        }
        Err(CliError::Failure(last))
    }
}

/// The gaps of the log of `run_dir` against its schedule, up to the newest checkpoint (or the
/// newest logged step, when later), one fault each.
fn completeness_faults(run_dir: &Path, config: &crate::config::Config, newest_checkpoint: u64) -> Vec<String> {
    let log_dir = crate::log::log_dir(run_dir);
    match read_run_log(run_dir) {
        Ok(log) => {
            let up_to = newest_checkpoint.max(last_logged_step(&log));
            log_gaps(&log, config, up_to).iter().map(|gap| format!("{}: {gap}", log_dir.display())).collect()
        }
        Err(e) => vec![e.to_string()],
    }
}

/// `squirm hash PATH`: `<hex> step=<N> t=<time>`.
pub fn hash(path: &Path) -> Result<(), CliError> {
    let loaded = if path.is_dir() {
        newest_valid_checkpoint(path, false)?
    } else {
        checkpoint::read(path).map_err(|e| CliError::Failure(e.to_string()))?
    };
    println!("{} step={} t={}", loaded.header.state_hash, loaded.header.step, loaded.header.time);
    Ok(())
}

/// `info` of one segment: a complete one must verify; a torn one is described as far as it
/// can be read, and said to be torn.
fn segment_info(path: &Path, json: bool) -> Result<(), CliError> {
    let verified = verify_segment(path);
    let info = describe_segment(path).map_err(|e| CliError::Failure(e.to_string()))?;
    if let Err(error) = verified
        && info.report.complete
    {
        return Err(CliError::Failure(error.to_string()));
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&info).expect("info serializes"));
        return Ok(());
    }
    let report = &info.report;
    let version = report.version.as_deref().unwrap_or("unknown");
    let state = if report.complete { "complete" } else { "torn" };
    println!(
        "segment {}: {state}, {} bytes, {} chunks, {} messages, squirm {version}",
        path.display(),
        report.bytes,
        report.chunks,
        report.messages
    );
    let steps = report.channels.values().filter_map(|channel| channel.first_step.zip(channel.last_step));
    let span = steps.reduce(|(first, last), (a, b)| (first.min(a), last.max(b)));
    if let (Some((first, last)), Some(start), Some(end)) = (span, info.first_time, info.last_time) {
        println!("  steps {first} to {last}, t = {start} to {end}");
    }
    for (topic, channel) in &report.channels {
        let steps = match (channel.first_step, channel.last_step) {
            (Some(first), Some(last)) => format!(", steps {first} to {last}"),
            _ => String::new(),
        };
        println!("  {topic:<24} {:<22} {} messages{steps}", channel.schema, channel.messages);
    }
    if !report.complete {
        let cause = match report.corrupted_chunks {
            0 => "torn: the writing process stopped early".to_string(),
            count => format!(
                "corrupt: {count} damaged chunks have valid data after them, which is damage to the file, not a \
                 writer that stopped early"
            ),
        };
        println!(
            "{cause}; the above is what its {} complete chunks hold, and what `squirm resume` on the run folder \
             keeps when it repairs the segment",
            report.chunks
        );
        if let Some(warning) = &report.warning {
            println!("  {warning}");
        }
    }
    Ok(())
}

#[derive(Serialize)]
struct CheckpointInfo {
    file: String,
    step: u64,
    time: f64,
    state_hash: String,
}

/// `squirm info PATH [--json]`.
pub fn info(path: &Path, json: bool) -> Result<(), CliError> {
    if is_extension(path, "mcap") {
        return segment_info(path, json);
    }
    if !path.is_dir() {
        let header = checkpoint::read_header(path).map_err(|e| CliError::Failure(e.to_string()))?;
        if json {
            println!("{}", serde_json::to_string_pretty(&header).expect("header serializes"));
        } else {
            println!(
                "checkpoint {}: step {} t={} state {}",
                path.display(),
                header.step,
                header.time,
                header.state_hash
            );
        }
        return Ok(());
    }
    let run_toml = path.join("run.toml");
    let config_text = std::fs::read_to_string(&run_toml)
        .map_err(|e| CliError::Usage(format!("{}: cannot read ({e}); is this a run folder?", run_toml.display())))?;
    let config = crate::config::Config::from_toml_with_overrides(&config_text, &[])
        .map_err(|e| CliError::Failure(format!("{}: {e}", run_toml.display())))?;
    let log = describe_log(path).map_err(|e| CliError::Failure(e.to_string()))?;
    let mut unreadable = Vec::new();
    let checkpoints: Vec<CheckpointInfo> = checkpoint::list(&path.join("checkpoints"))
        .into_iter()
        .filter_map(|(_, p)| match checkpoint::read_header(&p) {
            Ok(header) => Some(CheckpointInfo {
                file: p.file_name()?.to_string_lossy().into_owned(),
                step: header.step,
                time: header.time,
                state_hash: header.state_hash,
            }),
            Err(e) => {
                unreadable.push(e.to_string());
                None
            }
        })
        .collect();
    let squirmers = config.requested_squirmers();
    if json {
        let value = serde_json::json!({
            "run": path.display().to_string(),
            "cells": config.domain.cells,
            "length": config.domain.length,
            "boundary": config.domain.boundary,
            "re": config.fluid.re,
            "dt": config.time.dt,
            "steps": config.time.steps,
            "squirmers": squirmers,
            "obstacles": config.obstacles.len(),
            "log": log,
            "checkpoints": checkpoints,
            "unreadable_checkpoints": unreadable,
        });
        println!("{}", serde_json::to_string_pretty(&value).expect("info serializes"));
    } else {
        let d = &config.domain;
        println!("run {}", path.display());
        println!(
            "  grid {}x{}x{} over {:?}, z {}; Re = {}, dt = {}, {} steps",
            d.cells[0],
            d.cells[1],
            d.cells[2],
            d.length,
            d.boundary[2].name(),
            config.fluid.re,
            config.time.dt,
            config.time.steps
        );
        println!("  squirmers {squirmers} (beta = {}), obstacles {}", config.squirmers.beta, config.obstacles.len());
        print!("{log}");
        println!("checkpoints ({}):", checkpoints.len());
        for c in &checkpoints {
            println!("  {}  step {}  t={}  {}", c.file, c.step, c.time, c.state_hash);
        }
        for fault in &unreadable {
            println!("  unreadable: {fault}");
        }
    }
    Ok(())
}
