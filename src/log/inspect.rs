//! `squirm info` for logs: the segments of a run folder and its channels with message counts
//! and step ranges, as text or (through `Serialize`) JSON. Reads only each message's `step`,
//! not the whole record.

use super::decode::expected_schema;
use super::reader::{ChannelReport, SegmentReport};
use super::scan::{BatchError, Mode, Tables, scan_segment};
use super::{FOXGLOVE_TOPICS_PREFIX, LogError, log_dir, segment_paths};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

/// The log of a run folder.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct LogInfo {
    /// `DIR/log`.
    pub log_dir: PathBuf,
    /// One report per segment, in order.
    pub segments: Vec<SegmentReport>,
    /// Over all segments, by topic.
    pub channels: BTreeMap<String, ChannelInfo>,
    /// What torn segments lost, one line each.
    pub warnings: Vec<String>,
}

/// One channel over all segments.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ChannelInfo {
    pub schema: String,
    /// Messages in all segments, counting steps that a resumed run logged again.
    pub messages: u64,
    /// Distinct steps (squirm channels only): what the reader returns after de-duplication.
    pub steps: Option<u64>,
    pub first_step: Option<u64>,
    pub last_step: Option<u64>,
}

/// Just the step and time of a squirm record; the other fields are skipped unread.
#[derive(Deserialize)]
struct StepOnly {
    step: u64,
    time: f64,
}

/// One segment on its own, complete or torn: what a reader gets from it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentInfo {
    #[serde(flatten)]
    pub report: SegmentReport,
    /// Simulated time of the earliest and latest squirm record read.
    pub first_time: Option<f64>,
    pub last_time: Option<f64>,
}

/// Describe one segment, reading a torn one up to its last complete chunk (`report.complete`
/// says which it is, `report.warning` what a tear lost).
pub fn describe_segment(path: &Path) -> Result<SegmentInfo, LogError> {
    describe(path).map(|(info, _)| info)
}

/// The segment, and the steps of each squirm channel.
fn describe(path: &Path) -> Result<(SegmentInfo, BTreeMap<String, BTreeSet<u64>>), LogError> {
    let mut channel_steps: BTreeMap<u16, (u64, BTreeSet<u64>)> = BTreeMap::new();
    let mut times: Option<(f64, f64)> = None;
    let scan = scan_segment(path, Mode::Read, &mut |tables, batch| {
        let mut found = Vec::with_capacity(batch.len());
        for message in batch {
            found.push((message.channel_id, step_of(tables, message.channel_id, &message.data)?));
        }
        for (channel_id, record) in found {
            let entry = channel_steps.entry(channel_id).or_default();
            entry.0 += 1;
            if let Some(record) = record {
                entry.1.insert(record.step);
                let (first, last) = times.get_or_insert((record.time, record.time));
                *first = first.min(record.time);
                *last = last.max(record.time);
            }
        }
        Ok(())
    })?;
    let mut report = scan.report(path, BTreeMap::new());
    let mut steps: BTreeMap<String, BTreeSet<u64>> = BTreeMap::new();
    for (id, channel) in &scan.tables.channels {
        let (messages, channel_steps) = channel_steps.remove(id).unwrap_or_default();
        let schema = scan.tables.schemas.get(&channel.schema_id).map(|schema| schema.name.clone()).unwrap_or_default();
        report.channels.insert(
            channel.topic.clone(),
            ChannelReport {
                schema,
                messages,
                first_step: channel_steps.first().copied(),
                last_step: channel_steps.last().copied(),
            },
        );
        if is_squirm_topic(&channel.topic) {
            steps.insert(channel.topic.clone(), channel_steps);
        }
    }
    let info =
        SegmentInfo { report, first_time: times.map(|(first, _)| first), last_time: times.map(|(_, last)| last) };
    Ok((info, steps))
}

/// Describe the log of `run_dir`: every segment, and every channel with its message count and
/// step range.
pub fn describe_log(run_dir: &Path) -> Result<LogInfo, LogError> {
    let segment_list = segment_paths(run_dir)?;
    if segment_list.is_empty() {
        return Err(LogError::NoSegments { path: log_dir(run_dir) });
    }
    let mut segments = Vec::new();
    let mut warnings = Vec::new();
    let mut steps: BTreeMap<String, BTreeSet<u64>> = BTreeMap::new();
    for (_, path) in segment_list {
        let (info, segment_steps) = describe(&path)?;
        for (topic, topic_steps) in segment_steps {
            steps.entry(topic).or_default().extend(topic_steps);
        }
        warnings.extend(info.report.warning.clone());
        segments.push(info.report);
    }
    let mut channels: BTreeMap<String, ChannelInfo> = BTreeMap::new();
    for segment in &segments {
        for (topic, report) in &segment.channels {
            let info = channels.entry(topic.clone()).or_insert_with(|| ChannelInfo {
                schema: report.schema.clone(),
                messages: 0,
                steps: None,
                first_step: None,
                last_step: None,
            });
            info.messages += report.messages;
        }
    }
    for (topic, info) in &mut channels {
        if let Some(topic_steps) = steps.get(topic) {
            info.steps = Some(topic_steps.len() as u64);
            info.first_step = topic_steps.first().copied();
            info.last_step = topic_steps.last().copied();
        }
    }
    Ok(LogInfo { log_dir: log_dir(run_dir), segments, channels, warnings })
}

fn is_squirm_topic(topic: &str) -> bool {
    expected_schema(topic).is_some() && !topic.starts_with(FOXGLOVE_TOPICS_PREFIX)
}

/// The step and time of a squirm message, `None` for other channels.
fn step_of(tables: &Tables, channel_id: u16, data: &[u8]) -> Result<Option<StepOnly>, BatchError> {
    let channel = tables.channel(channel_id)?;
    if !is_squirm_topic(&channel.topic) {
        return Ok(None);
    }
    serde_json::from_slice::<StepOnly>(data).map(Some).map_err(|error| {
        BatchError::Invalid(format!(
            "{} message has no readable step and time: {}",
            channel.topic,
            super::one_line(&error.to_string())
        ))
    })
}

fn file_name(path: &Path) -> String {
    path.file_name().map(|name| name.to_string_lossy().into_owned()).unwrap_or_default()
}

impl fmt::Display for LogInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let bytes: u64 = self.segments.iter().map(|segment| segment.bytes).sum();
        writeln!(f, "log: {} ({} segments, {bytes} bytes)", self.log_dir.display(), self.segments.len())?;
        for segment in &self.segments {
            let state = if segment.complete { "complete" } else { "torn" };
            writeln!(
                f,
                "  {}  {state}  {} bytes  {} chunks  {} messages  squirm {}",
                file_name(&segment.path),
                segment.bytes,
                segment.chunks,
                segment.messages,
                segment.version.as_deref().unwrap_or("?")
            )?;
        }
        writeln!(f, "channels:")?;
        let width = self.channels.keys().map(String::len).max().unwrap_or(0);
        for (topic, info) in &self.channels {
            write!(f, "  {topic:width$}  {:22}  {:>7} messages", info.schema, info.messages)?;
            match (info.steps, info.first_step, info.last_step) {
                (Some(steps), Some(first), Some(last)) => writeln!(f, "  {steps} steps from {first} to {last}")?,
                _ => writeln!(f)?,
            }
        }
        for warning in &self.warnings {
            writeln!(f, "warning: {warning}")?;
        }
        Ok(())
    }
}
