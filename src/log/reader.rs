//! The run reader that replay, `diff` and `info` use: [`read_run_log`] reads every segment of
//! a run in order and decodes the squirm channels, de-duplicating the steps that a resumed run
//! logged again (the later copy kept). A torn segment is read as far as the scan keeps it
//! (`scan`), with a warning saying what was dropped.

use super::decode::{ChannelCounts, Decoded, decode_message};
use super::scan::{Mode, scan_segment};
use super::{LogError, log_dir, segment_paths};
use crate::simulation::records::{DiagnosticsRecord, FieldPlaneRecord, ObstaclesRecord, ParticlesRecord};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Everything the squirm channels of a run's log hold, sorted by step, one record per step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunLog {
    pub diagnostics: Vec<DiagnosticsRecord>,
    pub particles: Vec<ParticlesRecord>,
    pub obstacles: Vec<ObstaclesRecord>,
    /// By plane name (the `<name>` of `/fields/<name>`).
    pub fields: BTreeMap<String, Vec<FieldPlaneRecord>>,
    /// One report per segment, in order.
    pub segments: Vec<SegmentReport>,
    /// What was dropped from torn segments, one line each, naming the file.
    pub warnings: Vec<String>,
}

/// What one segment holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct SegmentReport {
    pub path: PathBuf,
    /// Ends with summary, footer and magic (written by a writer that finished).
    pub complete: bool,
    pub bytes: u64,
    /// Complete chunks read.
    pub chunks: u64,
    /// Messages read from them.
    pub messages: u64,
    /// squirm version from the `squirm` metadata record.
    pub version: Option<String>,
    /// By topic.
    pub channels: BTreeMap<String, ChannelReport>,
    /// For a torn segment: what was dropped and why.
    pub warning: Option<String>,
    /// Damaged chunks of a torn segment with valid data after them: damage to the file, not a
    /// writer that stopped early.
    pub corrupted_chunks: u64,
}

/// One channel of one segment.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ChannelReport {
    /// Schema name, e.g. `squirm.Particles`.
    pub schema: String,
    pub messages: u64,
    /// Smallest and largest step among the messages (squirm channels only).
    pub first_step: Option<u64>,
    pub last_step: Option<u64>,
}

/// Read every segment of `run_dir` in order and decode the squirm channels. Steps logged again
/// by a resumed run keep the later segment's copy.
pub fn read_run_log(run_dir: &Path) -> Result<RunLog, LogError> {
    let segments = segment_paths(run_dir)?;
    if segments.is_empty() {
        return Err(LogError::NoSegments { path: log_dir(run_dir) });
    }
    let paths: Vec<PathBuf> = segments.into_iter().map(|(_, path)| path).collect();
    read_segments(&paths)
}

/// [`read_run_log`] over the given segments, in the order given (`squirm diff` of two single
/// segments reads each as a one-segment log).
pub fn read_segments(segments: &[PathBuf]) -> Result<RunLog, LogError> {
    let mut diagnostics = BTreeMap::new();
    let mut particles = BTreeMap::new();
    let mut obstacles = BTreeMap::new();
    let mut fields: BTreeMap<String, BTreeMap<u64, FieldPlaneRecord>> = BTreeMap::new();
    let mut log = RunLog::default();
    for path in segments {
        let mut counts = ChannelCounts::default();
        let scan = scan_segment(path, Mode::Read, &mut |tables, batch| {
            let mut decoded = Vec::with_capacity(batch.len());
            for message in batch {
                let channel = tables.channel(message.channel_id)?;
                decoded.push((message.channel_id, decode_message(tables, channel, message)?));
            }
            // The whole batch decoded: only now does it count.
            for (channel_id, item) in &decoded {
                counts.add(*channel_id, item.as_ref().and_then(Decoded::step));
            }
            for item in decoded.into_iter().filter_map(|(_, item)| item) {
                match item {
                    Decoded::Diagnostics(record) => {
                        diagnostics.insert(record.step, record);
                    }
                    Decoded::Particles(record) => {
                        particles.insert(record.step, record);
                    }
                    Decoded::Obstacles(record) => {
                        obstacles.insert(record.step, record);
                    }
                    Decoded::Field(name, record) => {
                        fields.entry(name).or_default().insert(record.step, record);
                    }
                    Decoded::Other => {}
                }
            }
            Ok(())
        })?;
        let report = counts.report(path, &scan);
        log.warnings.extend(report.warning.clone());
        log.segments.push(report);
    }
    log.diagnostics = diagnostics.into_values().collect();
    log.particles = particles.into_values().collect();
    log.obstacles = obstacles.into_values().collect();
    log.fields = fields.into_iter().map(|(name, steps)| (name, steps.into_values().collect())).collect();
    Ok(log)
}
