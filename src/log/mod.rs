//! MCAP run logs, a file per job: the payload hash of the regression goldens (`sink`), the segment writer (`writer`) and its
//! Foxglove channels (`foxglove`, `live`); reading back: record framing (`framing`), scanning
//! and verification (`scan`), message decoding (`decode`), the run reader that replay uses
//! (`reader`), the repair of a torn segment on `resume` (`repair`), `info` (`inspect`) and the
//! completeness of a run's channels (`completeness`).
//!
//! A run folder holds one segment per `run` or `resume`, `DIR/log/segment-NNNN.mcap`. Each is a
//! valid, indexed MCAP file (zstd chunks, chunk and message indexes, summary, statistics) with
//! JSON messages whose JSON Schemas are the files in `schemas/`, compiled in byte for byte.
//!
//! Time stamps: a message's `log_time` and `publish_time` are the record's simulated time in
//! nanoseconds, `round(time * 1e9)` (see [`log_time_nanoseconds`]); the clock is never read, so
//! the same step always gets the same stamp, whatever the machine or a resume. One unit of
//! simulated time plays back as one second in Foxglove. `sequence` counts messages per channel,
//! carried across resume through [`ChannelSequences`] in the checkpoint.
//!
//! Payloads are exactly `serde_json::to_vec(record)`: serde_json writes floats in shortest
//! round-trip form and reads them back bitwise (`float_roundtrip`). serde_json would write a
//! NaN or infinity as `null`, so the writer refuses any non-finite value, naming the field.

mod completeness;
mod decode;
mod foxglove;
mod framing;
mod inspect;
mod live;
mod reader;
mod repair;
mod scan;
mod sink;
mod writer;

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use completeness::{LogGap, last_logged_step, log_gaps};
pub use inspect::{ChannelInfo, LogInfo, SegmentInfo, describe_log, describe_segment};
pub use live::{LiveError, LiveView};
pub use reader::{ChannelReport, RunLog, SegmentReport, read_run_log, read_segments};
pub use repair::{RepairReport, repair_segment};
pub use scan::verify_segment;
pub use sink::PayloadHash;
pub use writer::{ChannelLayout, LogMetadata, SegmentWriter};

/// The exact payload of a record (`simulation::records`) on its channel:
/// `serde_json::to_vec(record)`.
pub fn payload<T: Serialize>(record: &T) -> Vec<u8> {
    // Records are plain numbers, strings and vectors: serialization cannot fail.
    serde_json::to_vec(record).expect("a record serializes")
}

/// Topic of the `/diagnostics` channel.
pub const DIAGNOSTICS_TOPIC: &str = "/diagnostics";
/// Topic of the `/particles` channel.
pub const PARTICLES_TOPIC: &str = "/particles";
/// Topic of the `/obstacles` channel.
pub const OBSTACLES_TOPIC: &str = "/obstacles";
/// Prefix of the field-plane channels, `/fields/<name>`.
pub const FIELDS_TOPIC_PREFIX: &str = "/fields/";
/// Prefix of every Foxglove visualization channel.
pub const FOXGLOVE_TOPICS_PREFIX: &str = "/foxglove/";
/// Topic of the Foxglove scene (spheres, orientation arrows, obstacles).
pub const SCENE_TOPIC: &str = "/foxglove/scene";
/// Prefix of the Foxglove grid channels, `/foxglove/grid/<name>`.
pub const GRID_TOPIC_PREFIX: &str = "/foxglove/grid/";

/// A channel's JSON Schema as compiled into the binary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelSchema {
    /// MCAP schema name, e.g. `squirm.Particles`.
    pub name: &'static str,
    /// File name in `schemas/`.
    pub file: &'static str,
    /// The file's bytes, exactly as the MCAP schema record holds them.
    pub bytes: &'static [u8],
}

/// Schema of `/diagnostics`.
pub const DIAGNOSTICS_SCHEMA: ChannelSchema = ChannelSchema {
    name: "squirm.Diagnostics",
    file: "diagnostics.json",
    bytes: include_bytes!("../../schemas/diagnostics.json"),
};
/// Schema of `/particles`.
pub const PARTICLES_SCHEMA: ChannelSchema = ChannelSchema {
    name: "squirm.Particles",
    file: "particles.json",
    bytes: include_bytes!("../../schemas/particles.json"),
};
/// Schema of `/obstacles`.
pub const OBSTACLES_SCHEMA: ChannelSchema = ChannelSchema {
    name: "squirm.Obstacles",
    file: "obstacles.json",
    bytes: include_bytes!("../../schemas/obstacles.json"),
};
/// Schema of every `/fields/<name>` channel.
pub const FIELD_PLANE_SCHEMA: ChannelSchema = ChannelSchema {
    name: "squirm.FieldPlane",
    file: "field_plane.json",
    bytes: include_bytes!("../../schemas/field_plane.json"),
};
/// Foxglove's well-known scene schema, for `/foxglove/scene`.
pub const SCENE_UPDATE_SCHEMA: ChannelSchema = ChannelSchema {
    name: "foxglove.SceneUpdate",
    file: "foxglove.SceneUpdate.json",
    bytes: include_bytes!("../../schemas/foxglove.SceneUpdate.json"),
};
/// Foxglove's well-known grid schema, for `/foxglove/grid/<name>`.
pub const GRID_SCHEMA: ChannelSchema = ChannelSchema {
    name: "foxglove.Grid",
    file: "foxglove.Grid.json",
    bytes: include_bytes!("../../schemas/foxglove.Grid.json"),
};

/// Every schema the writer can emit.
pub const ALL_SCHEMAS: [ChannelSchema; 6] =
    [DIAGNOSTICS_SCHEMA, PARTICLES_SCHEMA, OBSTACLES_SCHEMA, FIELD_PLANE_SCHEMA, SCENE_UPDATE_SCHEMA, GRID_SCHEMA];

/// What went wrong with a log file. Every message is one line naming the file.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file system refused an operation.
    #[error("{}: cannot {action}: {source}", path.display())]
    Io {
        path: PathBuf,
        action: &'static str,
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed (usually an I/O error underneath).
    #[error("{}: writing the MCAP log failed: {reason}", path.display())]
    Mcap { path: PathBuf, reason: String },
    /// A record holds a NaN or an infinity; it is refused before it reaches the file.
    #[error("{}: {topic} at step {step}: {field} is {value}, not a finite number; it is not logged", path.display())]
    NonFinite { path: PathBuf, topic: String, step: u64, field: String, value: f64 },
    /// A record does not fit the channel layout (unknown plane, wrong array length, ...).
    #[error("{}: {topic} at step {step}: {reason}", path.display())]
    BadRecord { path: PathBuf, topic: String, step: u64, reason: String },
    /// The channel layout given to the writer is unusable.
    #[error("{}: bad channel layout: {reason}", path.display())]
    BadLayout { path: PathBuf, reason: String },
    /// The file is not MCAP at all.
    #[error("{}: not an MCAP file (it does not start with the MCAP magic bytes)", path.display())]
    NotMcap { path: PathBuf },
    /// The file is MCAP but damaged or incomplete where it must not be.
    #[error("{}: {reason}", path.display())]
    Corrupt { path: PathBuf, reason: String },
    /// A run folder without log segments.
    #[error("{}: no log segments (expected log/segment-NNNN.mcap)", path.display())]
    NoSegments { path: PathBuf },
    /// The channel-sequence table from checkpoint state does not decode; the caller names the
    /// checkpoint file.
    #[error("channel sequence table is corrupt: {reason}")]
    BadSequences { reason: String },
}

impl LogError {
    pub(crate) fn io(path: &Path, action: &'static str, source: std::io::Error) -> Self {
        LogError::Io { path: path.to_path_buf(), action, source }
    }

    pub(crate) fn corrupt(path: &Path, reason: impl Into<String>) -> Self {
        LogError::Corrupt { path: path.to_path_buf(), reason: reason.into() }
    }

    pub(crate) fn mcap(path: &Path, error: mcap::McapError) -> Self {
        match error {
            // The crate's own message for these hides the OS error ("No space left on device").
            mcap::McapError::Io(source) => {
                LogError::Io { path: path.to_path_buf(), action: "write the log segment", source }
            }
            other => LogError::Mcap { path: path.to_path_buf(), reason: one_line(&other.to_string()) },
        }
    }
}

/// Collapse a possibly multi-line message from a dependency into one line.
pub(crate) fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Next `sequence` number of each channel, by topic. Saved in checkpoints so that a resumed run
/// continues every channel's count where the checkpointed run stood.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ChannelSequences {
    next: BTreeMap<String, u32>,
}

impl ChannelSequences {
    /// An empty table: every channel starts at sequence 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// The sequence number the next message on `topic` gets.
    pub fn next(&self, topic: &str) -> u32 {
        self.next.get(topic).copied().unwrap_or(0)
    }

    /// Set the next sequence number of `topic`.
    pub fn set(&mut self, topic: &str, next: u32) {
        self.next.insert(topic.to_string(), next);
    }

    /// Topics and their next sequence numbers, sorted by topic.
    pub fn iter(&self) -> impl Iterator<Item = (&str, u32)> {
        self.next.iter().map(|(topic, next)| (topic.as_str(), *next))
    }

    /// Canonical bytes for checkpoint state: entry count (u32 LE), then per topic in sorted
    /// order its UTF-8 length (u32 LE), its bytes and the next sequence (u32 LE).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        bytes.extend_from_slice(&(self.next.len() as u32).to_le_bytes());
        for (topic, next) in &self.next {
            bytes.extend_from_slice(&(topic.len() as u32).to_le_bytes());
            bytes.extend_from_slice(topic.as_bytes());
            bytes.extend_from_slice(&next.to_le_bytes());
        }
        bytes
    }

    /// Inverse of [`ChannelSequences::to_bytes`]; refuses anything but its exact output.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, LogError> {
        fn take<'a>(bytes: &mut &'a [u8], count: usize) -> Result<&'a [u8], LogError> {
            if bytes.len() < count {
                return Err(LogError::BadSequences { reason: "it ends early".into() });
            }
            let (head, tail) = bytes.split_at(count);
            *bytes = tail;
            Ok(head)
        }
        fn take_u32(bytes: &mut &[u8]) -> Result<u32, LogError> {
            let head = take(bytes, 4)?;
            Ok(u32::from_le_bytes([head[0], head[1], head[2], head[3]]))
        }
        let mut rest = bytes;
        let count = take_u32(&mut rest)?;
        let mut table = ChannelSequences::new();
        let mut previous: Option<String> = None;
        for _ in 0..count {
            let length = take_u32(&mut rest)? as usize;
            let topic = std::str::from_utf8(take(&mut rest, length)?)
                .map_err(|_| LogError::BadSequences { reason: "a topic is not UTF-8".into() })?
                .to_string();
            if previous.as_ref().is_some_and(|previous| *previous >= topic) {
                return Err(LogError::BadSequences { reason: "topics are not sorted".into() });
            }
            let next = take_u32(&mut rest)?;
            table.next.insert(topic.clone(), next);
            previous = Some(topic);
        }
        if !rest.is_empty() {
            return Err(LogError::BadSequences { reason: format!("{} bytes follow the table", rest.len()) });
        }
        Ok(table)
    }
}

/// `round(time * 1e9)`: the log and publish time, in nanoseconds, of a record at simulated
/// `time`. `None` when `time` is negative, not finite, or too large for a u64 of nanoseconds.
pub fn log_time_nanoseconds(time: f64) -> Option<u64> {
    // 2^64 as f64 is exact; any product below it converts without saturation.
    const LIMIT: f64 = 18_446_744_073_709_551_616.0;
    let nanoseconds = (time * 1e9).round();
    (time.is_finite() && time >= 0.0 && nanoseconds < LIMIT).then_some(nanoseconds as u64)
}

/// `DIR/log`, where a run's segments live.
pub fn log_dir(run_dir: &Path) -> PathBuf {
    run_dir.join("log")
}

/// `DIR/log/segment-NNNN.mcap` for segment number `index`.
pub fn segment_path(run_dir: &Path, index: u32) -> PathBuf {
    log_dir(run_dir).join(format!("segment-{index:04}.mcap"))
}

/// The run's segments as (number, path), sorted by number. An absent `log` folder gives an
/// empty list; other files in it (such as a repair's temporary file) are ignored.
pub fn segment_paths(run_dir: &Path) -> Result<Vec<(u32, PathBuf)>, LogError> {
    let dir = log_dir(run_dir);
    let entries = match std::fs::read_dir(&dir) {
        Ok(entries) => entries,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(error) => return Err(LogError::io(&dir, "list the log folder", error)),
    };
    let mut segments = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|error| LogError::io(&dir, "list the log folder", error))?;
        let name = entry.file_name();
        let Some(number) = name
            .to_str()
            .and_then(|name| name.strip_prefix("segment-"))
            .and_then(|name| name.strip_suffix(".mcap"))
            .filter(|digits| !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|digits| digits.parse::<u32>().ok())
        else {
            continue;
        };
        segments.push((number, entry.path()));
    }
    segments.sort();
    Ok(segments)
}
