//! Reading segments back: [`read_run_log`] for replay (every segment in order, steps that a
//! resumed run logged again de-duplicated, the later copy kept), [`verify_segment`] for
//! `squirm verify`, and [`repair_segment`], which `resume` runs on a torn segment.
//!
//! The reader frames the MCAP records itself and bounds every length by the bytes actually
//! present, so no input, however damaged, makes it panic or allocate beyond the file's size
//! (chunk decompression is capped by the chunk's declared size). Record bodies are parsed with
//! the `mcap` crate's `parse_record`, only for the record kinds whose parsing is bounds-checked.
//!
//! A segment that ends with a footer and the closing magic is complete, and any fault in it
//! is an error: the file is corrupt. A segment without them was left by a process that was
//! killed: it is read up to its last complete chunk (a chunk is taken whole or not at all),
//! skipping any chunk in between that fails its checks, and a warning says what was dropped.

use super::records::{DiagnosticsRecord, FieldPlaneRecord, ObstaclesRecord, ParticlesRecord};
use super::writer::segment_options;
use super::{
    DIAGNOSTICS_SCHEMA, DIAGNOSTICS_TOPIC, FIELD_PLANE_SCHEMA, FIELDS_TOPIC_PREFIX, GRID_SCHEMA, GRID_TOPIC_PREFIX,
    LogError, OBSTACLES_SCHEMA, OBSTACLES_TOPIC, PARTICLES_SCHEMA, PARTICLES_TOPIC, SCENE_TOPIC, SCENE_UPDATE_SCHEMA,
    log_dir, segment_paths,
};
use mcap::records::{MessageHeader, Metadata, Record, op};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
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

/// What [`repair_segment`] did.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RepairReport {
    pub path: PathBuf,
    /// The segment was already complete and valid; nothing was rewritten.
    pub already_complete: bool,
    pub chunks_kept: u64,
    pub messages_kept: u64,
    pub bytes_before: u64,
    pub bytes_after: u64,
    /// What the torn tail held that could not be kept.
    pub dropped: Option<String>,
    /// Damaged chunks skipped (every chunk that verifies is kept).
    pub damaged_chunks: u64,
    /// The original file, kept as `*.mcap.torn` when damaged chunks were skipped.
    pub kept_original: Option<PathBuf>,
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

/// Check that `path` is a complete, valid MCAP segment: magic, records, chunk CRCs, data and
/// summary CRCs, statistics and chunk indexes agreeing with the data, footer; and that every
/// message parses as its channel's JSON (squirm channels as their record type).
pub fn verify_segment(path: &Path) -> Result<SegmentReport, LogError> {
    let mut counts = ChannelCounts::default();
    let scan = scan_segment(path, Mode::Verify, &mut |tables, batch| {
        for message in batch {
            let channel = tables.channel(message.channel_id)?;
            let item = decode_message(tables, channel, message)?;
            counts.add(message.channel_id, item.as_ref().and_then(Decoded::step));
        }
        Ok(())
    })?;
    Ok(counts.report(path, &scan))
}

/// Rewrite a torn segment (one without summary and footer) as a valid, indexed MCAP file
/// holding its metadata, channels and every chunk that verifies. Atomic: the new file is
/// written beside it, synced, and renamed over it. A complete segment is only verified, never rewritten.
pub fn repair_segment(path: &Path) -> Result<RepairReport, LogError> {
    let bytes_before = file_length(path)?;
    if looks_complete(path)? {
        let report = verify_segment(path)?;
        return Ok(RepairReport {
            path: path.to_path_buf(),
            already_complete: true,
            chunks_kept: report.chunks,
            messages_kept: report.messages,
            bytes_before,
            bytes_after: bytes_before,
            dropped: None,
            damaged_chunks: 0,
            kept_original: None,
        });
    }
    let name = path.file_name().map(|name| name.to_string_lossy().into_owned()).unwrap_or_default();
    let temporary = path.with_file_name(format!("{name}.repair.tmp"));
    let mut output = RepairOutput::create(&temporary)?;
    let written =
        scan_segment(path, Mode::Read, &mut |tables, batch| output.write_batch(tables, batch)).and_then(|scan| {
            output.declare(&scan.tables).map_err(BatchError::into_log_error(&temporary))?;
            Ok(scan)
        });
    let (chunks_kept, messages_kept) = (output.chunks, output.messages);
    let scan = match written.and_then(|scan| output.finish().map(|()| scan)) {
        Ok(scan) => scan,
        Err(error) => {
            // Best effort: the torn segment itself is untouched, only the partial repair goes.
            let _ = std::fs::remove_file(&temporary);
            return Err(error);
        }
    };
    // The original stays reachable as `*.mcap.torn` (a second name, so the segment's own name
    // never goes missing) until the repaired file has replaced it; it is kept for good when
    // damaged chunks were skipped, since only it still holds their bytes.
    let original = path.with_file_name(format!("{name}.torn"));
    let keep_original = |error| LogError::io(&original, "keep the torn segment", error);
    match std::fs::remove_file(&original) {
        Err(error) if error.kind() != std::io::ErrorKind::NotFound => return Err(keep_original(error)),
        _ => {}
    }
    std::fs::hard_link(path, &original).map_err(keep_original)?;
    std::fs::rename(&temporary, path)
        .map_err(|error| LogError::io(path, "replace the torn segment with its repair", error))?;
    if let Some(parent) = path.parent().filter(|parent| !parent.as_os_str().is_empty()) {
        File::open(parent)
            .and_then(|folder| folder.sync_all())
            .map_err(|error| LogError::io(parent, "sync the log folder", error))?;
    }
    let kept_original = if scan.damaged.is_empty() {
        std::fs::remove_file(&original).map_err(keep_original)?;
        None
    } else {
        Some(original)
    };
    Ok(RepairReport {
        path: path.to_path_buf(),
        already_complete: false,
        chunks_kept,
        messages_kept,
        bytes_before,
        bytes_after: file_length(path)?,
        dropped: scan.warning,
        damaged_chunks: scan.damaged.len() as u64,
        kept_original,
    })
}

/// The repaired file being written.
struct RepairOutput {
    path: PathBuf,
    writer: mcap::Writer<std::io::BufWriter<File>>,
    metadata_written: usize,
    schemas: BTreeSet<u16>,
    channels: BTreeSet<u16>,
    chunks: u64,
    messages: u64,
}

impl RepairOutput {
    fn create(path: &Path) -> Result<Self, LogError> {
        let file = File::create(path).map_err(|error| LogError::io(path, "create the repaired segment", error))?;
        let writer = segment_options(env!("CARGO_PKG_VERSION"))
            .create(std::io::BufWriter::new(file))
            .map_err(|error| LogError::mcap(path, error))?;
        Ok(RepairOutput {
            path: path.to_path_buf(),
            writer,
            metadata_written: 0,
            schemas: BTreeSet::new(),
            channels: BTreeSet::new(),
            chunks: 0,
            messages: 0,
        })
    }

    /// Write the metadata, schemas and channels not yet written, keeping their ids.
    fn declare(&mut self, tables: &Tables) -> Result<(), BatchError> {
        let fatal = |error| BatchError::Fatal(LogError::mcap(&self.path, error));
        for metadata in &tables.metadata[self.metadata_written..] {
            self.writer.write_metadata(metadata).map_err(fatal)?;
        }
        self.metadata_written = tables.metadata.len();
        let mut declared = false;
        for (id, schema) in &tables.schemas {
            if self.schemas.insert(*id) {
                self.writer.add_schema_with_id(*id, &schema.name, &schema.encoding, &schema.data).map_err(fatal)?;
                declared = true;
            }
        }
        for (id, channel) in &tables.channels {
            if self.channels.insert(*id) {
                self.writer
                    .add_channel_with_id(
                        *id,
                        channel.schema_id,
                        &channel.topic,
                        &channel.message_encoding,
                        &channel.metadata,
                    )
                    .map_err(fatal)?;
                declared = true;
            }
        }
        if declared {
            self.writer.flush().map_err(fatal)?;
        }
        Ok(())
    }

    /// One complete chunk of the torn file becomes one chunk of the repair.
    fn write_batch(&mut self, tables: &Tables, batch: &[RawMessage]) -> Result<(), BatchError> {
        self.declare(tables)?;
        for message in batch {
            let header = MessageHeader {
                channel_id: message.channel_id,
                sequence: message.sequence,
                log_time: message.log_time,
                publish_time: message.publish_time,
            };
            self.writer
                .write_to_known_channel(&header, &message.data)
                .map_err(|error| BatchError::Fatal(LogError::mcap(&self.path, error)))?;
        }
        self.writer.flush().map_err(|error| BatchError::Fatal(LogError::mcap(&self.path, error)))?;
        self.chunks += 1;
        self.messages += batch.len() as u64;
        Ok(())
    }

    fn finish(mut self) -> Result<(), LogError> {
        self.writer.finish().map_err(|error| LogError::mcap(&self.path, error))?;
        let file = self
            .writer
            .into_inner()
            .into_inner()
            .map_err(|error| LogError::io(&self.path, "write the repaired segment", error.into_error()))?;
        file.sync_all().map_err(|error| LogError::io(&self.path, "sync the repaired segment", error))
    }
}

/// A decoded message.
enum Decoded {
    Diagnostics(DiagnosticsRecord),
    Particles(ParticlesRecord),
    Obstacles(ObstaclesRecord),
    Field(String, FieldPlaneRecord),
    /// A Foxglove or unknown channel: checked to be JSON, step unknown.
    Other,
}

impl Decoded {
    fn step(&self) -> Option<u64> {
        match self {
            Decoded::Diagnostics(record) => Some(record.step),
            Decoded::Particles(record) => Some(record.step),
            Decoded::Obstacles(record) => Some(record.step),
            Decoded::Field(_, record) => Some(record.step),
            Decoded::Other => None,
        }
    }
}

/// The schema name a squirm or Foxglove topic must carry.
pub(crate) fn expected_schema(topic: &str) -> Option<&'static str> {
    match topic {
        DIAGNOSTICS_TOPIC => Some(DIAGNOSTICS_SCHEMA.name),
        PARTICLES_TOPIC => Some(PARTICLES_SCHEMA.name),
        OBSTACLES_TOPIC => Some(OBSTACLES_SCHEMA.name),
        SCENE_TOPIC => Some(SCENE_UPDATE_SCHEMA.name),
        _ if topic.starts_with(FIELDS_TOPIC_PREFIX) => Some(FIELD_PLANE_SCHEMA.name),
        _ if topic.starts_with(GRID_TOPIC_PREFIX) => Some(GRID_SCHEMA.name),
        _ => None,
    }
}

/// Decode one message by its topic. Unknown topics and Foxglove channels are only parsed as
/// JSON; `Ok(None)` for a channel in another encoding, which squirm never writes but may skip.
fn decode_message(
    tables: &Tables,
    channel: &ChannelEntry,
    message: &RawMessage,
) -> Result<Option<Decoded>, BatchError> {
    let topic = channel.topic.as_str();
    let invalid = |what: String| BatchError::Invalid(format!("{topic} message {}: {what}", message.sequence));
    if let Some(expected) = expected_schema(topic) {
        let schema = tables.schemas.get(&channel.schema_id);
        if schema.map(|schema| schema.name.as_str()) != Some(expected) {
            return Err(invalid(format!("channel schema is not {expected}")));
        }
        if channel.message_encoding != "json" {
            return Err(invalid(format!("encoding {:?} is not json", channel.message_encoding)));
        }
    } else if channel.message_encoding != "json" {
        return Ok(None);
    }
    fn parse<T: serde::de::DeserializeOwned>(data: &[u8]) -> Result<T, String> {
        serde_json::from_slice(data).map_err(|error| super::one_line(&error.to_string()))
    }
    let data = &message.data;
    let decoded = match topic {
        DIAGNOSTICS_TOPIC => Decoded::Diagnostics(parse(data).map_err(invalid)?),
        PARTICLES_TOPIC => Decoded::Particles(parse(data).map_err(invalid)?),
        OBSTACLES_TOPIC => Decoded::Obstacles(parse(data).map_err(invalid)?),
        _ if topic.starts_with(FIELDS_TOPIC_PREFIX) => {
            let name = topic[FIELDS_TOPIC_PREFIX.len()..].to_string();
            let record: FieldPlaneRecord = parse(data).map_err(invalid)?;
            if record.name != name {
                return Err(invalid(format!("plane name {:?} differs from the topic", record.name)));
            }
            Decoded::Field(name, record)
        }
        _ => {
            parse::<serde::de::IgnoredAny>(data).map_err(invalid)?;
            Decoded::Other
        }
    };
    Ok(Some(decoded))
}

/// Per-channel message counts and step ranges of one segment.
#[derive(Default)]
struct ChannelCounts {
    by_channel: BTreeMap<u16, (u64, Option<(u64, u64)>)>,
}

impl ChannelCounts {
    fn add(&mut self, channel_id: u16, step: Option<u64>) {
        let entry = self.by_channel.entry(channel_id).or_insert((0, None));
        entry.0 += 1;
        if let Some(step) = step {
            entry.1 = Some(match entry.1 {
                None => (step, step),
                Some((first, last)) => (first.min(step), last.max(step)),
            });
        }
    }

    fn report(&self, path: &Path, scan: &Scan) -> SegmentReport {
        let channels = scan
            .tables
            .channels
            .iter()
            .map(|(id, channel)| {
                let (messages, steps) = self.by_channel.get(id).copied().unwrap_or((0, None));
                let schema =
                    scan.tables.schemas.get(&channel.schema_id).map(|schema| schema.name.clone()).unwrap_or_default();
                let report = ChannelReport {
                    schema,
                    messages,
                    first_step: steps.map(|steps| steps.0),
                    last_step: steps.map(|steps| steps.1),
                };
                (channel.topic.clone(), report)
            })
            .collect();
        scan.report(path, channels)
    }
}

// ---------------------------------------------------------------------------------------------
// The record scanner.

/// A schema record.
pub(crate) struct SchemaEntry {
    pub(crate) name: String,
    pub(crate) encoding: String,
    pub(crate) data: Vec<u8>,
}

/// A channel record.
pub(crate) struct ChannelEntry {
    pub(crate) schema_id: u16,
    pub(crate) topic: String,
    pub(crate) message_encoding: String,
    pub(crate) metadata: BTreeMap<String, String>,
}

/// A message record.
pub(crate) struct RawMessage {
    pub(crate) channel_id: u16,
    pub(crate) sequence: u32,
    pub(crate) log_time: u64,
    pub(crate) publish_time: u64,
    pub(crate) data: Vec<u8>,
}

/// Schemas, channels and metadata seen so far.
#[derive(Default)]
pub(crate) struct Tables {
    pub(crate) schemas: BTreeMap<u16, SchemaEntry>,
    pub(crate) channels: BTreeMap<u16, ChannelEntry>,
    pub(crate) metadata: Vec<Metadata>,
}

impl Tables {
    pub(crate) fn channel(&self, id: u16) -> Result<&ChannelEntry, BatchError> {
        self.channels.get(&id).ok_or_else(|| BatchError::Invalid(format!("a message refers to unknown channel {id}")))
    }
}

/// Why a batch of messages was refused.
pub(crate) enum BatchError {
    /// The content is wrong: a fault of the file (an error, or the end of a torn segment).
    Invalid(String),
    /// Something else failed (writing a repair): always an error.
    Fatal(LogError),
}

impl BatchError {
    fn into_log_error(path: &Path) -> impl Fn(BatchError) -> LogError + '_ {
        move |error| match error {
            BatchError::Invalid(reason) => LogError::corrupt(path, reason),
            BatchError::Fatal(error) => error,
        }
    }
}

/// Receives each batch of messages: a complete chunk, or one message outside chunks.
pub(crate) type BatchSink<'a> = dyn FnMut(&Tables, &[RawMessage]) -> Result<(), BatchError> + 'a;

/// How strict the scan is.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    /// Faults of a complete segment are errors; a torn segment is read up to its last
    /// complete chunk.
    Read,
    /// The segment must be complete, with every CRC, index and count right.
    Verify,
}

/// What a scan found.
pub(crate) struct Scan {
    pub(crate) tables: Tables,
    pub(crate) complete: bool,
    pub(crate) bytes: u64,
    pub(crate) chunks: u64,
    pub(crate) messages: u64,
    pub(crate) warning: Option<String>,
    /// Damaged chunks of a torn segment that were skipped, one description each.
    pub(crate) damaged: Vec<String>,
}

impl Scan {
    /// The report of the segment at `path` that this scan read, with its `channels`.
    pub(crate) fn report(&self, path: &Path, channels: BTreeMap<String, ChannelReport>) -> SegmentReport {
        SegmentReport {
            path: path.to_path_buf(),
            complete: self.complete,
            bytes: self.bytes,
            chunks: self.chunks,
            messages: self.messages,
            version: self.version(),
            channels,
            warning: self.warning.clone(),
        }
    }

    /// squirm version from the `squirm` metadata record.
    pub(crate) fn version(&self) -> Option<String> {
        self.tables
            .metadata
            .iter()
            .find(|metadata| metadata.name == "squirm")
            .and_then(|metadata| metadata.metadata.get("version").cloned())
    }
}

const MAGIC: &[u8] = mcap::MAGIC;
/// Opcode, length and the 20-byte body of a footer record.
const FOOTER_RECORD_BYTES: u64 = 1 + 8 + 20;
/// Largest chunk the reader decompresses, uncompressed.
const MAX_CHUNK_BYTES: u64 = 1 << 30;
/// Largest record the reader reads: a chunk of the largest size plus its header, with room for
/// a compressor's worst case.
const MAX_RECORD_BYTES: u64 = MAX_CHUNK_BYTES + (MAX_CHUNK_BYTES >> 7) + (1 << 20);

fn file_length(path: &Path) -> Result<u64, LogError> {
    std::fs::metadata(path)
        .map(|metadata| metadata.len())
        .map_err(|error| LogError::io(path, "read the log segment", error))
}

/// Does the file end with a footer record and the closing magic?
fn looks_complete(path: &Path) -> Result<bool, LogError> {
    let read_error = |error| LogError::io(path, "read the log segment", error);
    let mut file = File::open(path).map_err(read_error)?;
    let length = file.metadata().map_err(read_error)?.len();
    let tail_length = FOOTER_RECORD_BYTES + MAGIC.len() as u64;
    if length < MAGIC.len() as u64 + tail_length {
        return Ok(false);
    }
    file.seek(SeekFrom::Start(length - tail_length)).map_err(read_error)?;
    let mut tail = [0u8; (FOOTER_RECORD_BYTES as usize) + 8];
    file.read_exact(&mut tail).map_err(read_error)?;
    Ok(tail[0] == op::FOOTER && tail[1..9] == 20u64.to_le_bytes() && &tail[29..] == MAGIC)
}

/// What an incomplete file lacks at its end: the closing magic alone (the footer record is the
/// last thing in the file, followed by part of the magic or none of it), or summary and footer.
fn missing_tail(path: &Path) -> Result<String, LogError> {
    let read_error = |error| LogError::io(path, "read the log segment", error);
    let mut file = File::open(path).map_err(read_error)?;
    let length = file.metadata().map_err(read_error)?.len();
    let tail_length = (FOOTER_RECORD_BYTES + MAGIC.len() as u64).min(length);
    file.seek(SeekFrom::Start(length - tail_length)).map_err(read_error)?;
    let mut tail = vec![0u8; tail_length as usize];
    file.read_exact(&mut tail).map_err(read_error)?;
    for kept in (0..MAGIC.len()).rev() {
        let footer_length = FOOTER_RECORD_BYTES as usize;
        if length < (MAGIC.len() + footer_length + kept) as u64 || tail.len() < footer_length + kept {
            continue;
        }
        let footer = &tail[tail.len() - kept - footer_length..tail.len() - kept];
        if footer[0] == op::FOOTER && footer[1..9] == 20u64.to_le_bytes() && tail[tail.len() - kept..] == MAGIC[..kept]
        {
            return Ok(format!(
                "summary and footer are complete but the closing magic after them is not ({kept} of its {} bytes)",
                MAGIC.len()
            ));
        }
    }
    Ok("no summary and footer: the writing process stopped early".to_string())
}

/// Reads records sequentially, keeping the data and summary section CRCs.
struct RecordSource {
    reader: BufReader<File>,
    offset: u64,
    length: u64,
    data_crc: crc32fast::Hasher,
    summary_crc: crc32fast::Hasher,
    in_summary: bool,
}

/// One framed record.
struct RawRecord {
    opcode: u8,
    offset: u64,
    body: Vec<u8>,
}

impl RecordSource {
    fn read_exact(&mut self, buffer: &mut [u8]) -> Result<(), String> {
        self.reader.read_exact(buffer).map_err(|error| format!("read failed at byte {}: {error}", self.offset))?;
        self.offset += buffer.len() as u64;
        Ok(())
    }

    fn hash(&mut self, bytes: &[u8]) {
        if self.in_summary {
            self.summary_crc.update(bytes);
        } else {
            self.data_crc.update(bytes);
        }
    }

    /// The next record; `Ok(None)` exactly at the end of the file.
    fn next(&mut self) -> Result<Option<RawRecord>, String> {
        let offset = self.offset;
        let remaining = self.length - offset;
        if remaining == 0 {
            return Ok(None);
        }
        if remaining < 9 {
            return Err(format!("the file ends inside a record header at byte {offset}"));
        }
        let mut header = [0u8; 9];
        self.read_exact(&mut header)?;
        let opcode = header[0];
        let mut length_bytes = [0u8; 8];
        length_bytes.copy_from_slice(&header[1..]);
        let body_length = u64::from_le_bytes(length_bytes);
        if body_length > remaining - 9 {
            return Err(format!("the file ends inside a {} record that starts at byte {offset}", record_name(opcode)));
        }
        // The file's length alone does not bound a record: a sparse file can claim terabytes.
        if body_length > MAX_RECORD_BYTES {
            return Err(format!(
                "the {} record at byte {offset} claims {body_length} bytes, more than the {MAX_RECORD_BYTES} \
                 any squirm record can hold",
                record_name(opcode)
            ));
        }
        let mut body = vec![0u8; body_length as usize];
        self.read_exact(&mut body)?;
        if opcode == op::DATA_END {
            // The data section CRC stops before the data end record; the summary CRC starts
            // after it.
            self.in_summary = true;
        } else if opcode == op::FOOTER {
            self.summary_crc.update(&header);
            self.summary_crc.update(&body[..body.len().min(16)]);
        } else {
            self.hash(&header);
            self.hash(&body);
        }
        Ok(Some(RawRecord { opcode, offset, body }))
    }
}

fn record_name(opcode: u8) -> String {
    match opcode {
        op::HEADER => "header".into(),
        op::FOOTER => "footer".into(),
        op::SCHEMA => "schema".into(),
        op::CHANNEL => "channel".into(),
        op::MESSAGE => "message".into(),
        op::CHUNK => "chunk".into(),
        op::MESSAGE_INDEX => "message index".into(),
        op::CHUNK_INDEX => "chunk index".into(),
        op::ATTACHMENT => "attachment".into(),
        op::ATTACHMENT_INDEX => "attachment index".into(),
        op::STATISTICS => "statistics".into(),
        op::METADATA => "metadata".into(),
        op::METADATA_INDEX => "metadata index".into(),
        op::SUMMARY_OFFSET => "summary offset".into(),
        op::DATA_END => "data end".into(),
        other => format!("opcode 0x{other:02x}"),
    }
}

/// Parse a record body with the `mcap` crate. Attachments are never handed over: the crate
/// slices their bodies without checking lengths first.
fn parse(opcode: u8, offset: u64, body: &[u8]) -> Result<Record<'_>, String> {
    if matches!(opcode, op::ATTACHMENT) {
        return Err(format!("unexpected attachment record at byte {offset}"));
    }
    mcap::parse_record(opcode, body).map_err(|error| {
        format!(
            "{} record at byte {offset} does not parse: {}",
            record_name(opcode),
            super::one_line(&error.to_string())
        )
    })
}

/// What the summary section said, for the verify checks.
#[derive(Default)]
struct SummaryFacts {
    statistics: Option<mcap::records::Statistics>,
    chunk_index_offsets: Vec<u64>,
    first_record: Option<u64>,
}

/// Scan a segment record by record, handing every complete chunk's messages (or a message
/// outside chunks) to `on_batch` as one batch.
pub(crate) fn scan_segment(path: &Path, mode: Mode, on_batch: &mut BatchSink<'_>) -> Result<Scan, LogError> {
    let read_error = |error| LogError::io(path, "read the log segment", error);
    let file = File::open(path).map_err(read_error)?;
    let length = file.metadata().map_err(read_error)?.len();
    let complete_tail = looks_complete(path)?;
    let mut source = RecordSource {
        reader: BufReader::with_capacity(1 << 20, file),
        offset: 0,
        length,
        data_crc: crc32fast::Hasher::new(),
        summary_crc: crc32fast::Hasher::new(),
        in_summary: false,
    };
    let mut scan = Scan {
        tables: Tables::default(),
        complete: false,
        bytes: length,
        chunks: 0,
        messages: 0,
        warning: None,
        damaged: Vec::new(),
    };
    let magic_present = (length as usize).min(MAGIC.len());
    let mut magic = vec![0u8; magic_present];
    source.read_exact(&mut magic).map_err(|reason| LogError::corrupt(path, reason))?;
    source.data_crc.update(&magic);
    if magic[..] != MAGIC[..magic_present] {
        return Err(LogError::NotMcap { path: path.to_path_buf() });
    }
    if mode == Mode::Verify && !complete_tail {
        let missing = missing_tail(path)?;
        return Err(LogError::corrupt(path, format!("{missing} (`squirm resume` repairs the segment)")));
    }
    // In a torn segment, a chunk that fails its checks is skipped and reading goes on: the
    // records after it are framed by their own lengths and carry their own CRCs, so every chunk
    // that verifies is kept. In a complete segment any fault is corruption.
    let skip_damaged = mode == Mode::Read && !complete_tail;
    let outcome = scan_records(&mut source, mode, skip_damaged, &mut scan, on_batch);
    match outcome {
        Ok(()) => {
            scan.complete = true;
            Ok(scan)
        }
        Err(BatchError::Fatal(error)) => Err(error),
        Err(BatchError::Invalid(reason)) if complete_tail || mode == Mode::Verify => {
            Err(LogError::corrupt(path, reason))
        }
        Err(BatchError::Invalid(reason)) => {
            let missing = missing_tail(path)?;
            let damaged = match scan.damaged.len() {
                0 => String::new(),
                count => format!("; skipped {count} damaged chunks: {}", scan.damaged.join("; ")),
            };
            scan.warning = Some(format!(
                "{}: torn segment ({missing}): kept {} complete chunks with {} messages, dropped bytes {}..{}: {reason}{damaged}",
                path.display(),
                scan.chunks,
                scan.messages,
                source.offset.min(length),
                length
            ));
            Ok(scan)
        }
    }
}

fn scan_records(
    source: &mut RecordSource,
    mode: Mode,
    skip_damaged: bool,
    scan: &mut Scan,
    on_batch: &mut BatchSink<'_>,
) -> Result<(), BatchError> {
    let invalid = BatchError::Invalid;
    if source.length < MAGIC.len() as u64 {
        return Err(invalid(format!("the file ends inside the opening magic ({} bytes)", source.length)));
    }
    let mut chunk_offsets = BTreeSet::new();
    let mut message_counts: BTreeMap<u16, u64> = BTreeMap::new();
    let mut summary = SummaryFacts::default();
    let mut seen_header = false;
    let mut data_end = false;
    loop {
        let Some(record) = source.next().map_err(invalid)? else {
            return Err(invalid(format!("the file ends after byte {} without a footer", source.offset)));
        };
        let RawRecord { opcode, offset, body } = record;
        if !seen_header {
            if opcode != op::HEADER {
                return Err(invalid("the first record is not a header".into()));
            }
            parse(opcode, offset, &body).map_err(invalid)?;
            seen_header = true;
            continue;
        }
        if data_end {
            summary.first_record.get_or_insert(offset);
        }
        match opcode {
            op::SCHEMA | op::CHANNEL => {
                let record = parse(opcode, offset, &body).map_err(invalid)?;
                add_definition(&mut scan.tables, record, data_end).map_err(invalid)?;
            }
            op::MESSAGE | op::CHUNK if data_end => {
                return Err(invalid(format!("{} record in the summary section at byte {offset}", record_name(opcode))));
            }
            op::MESSAGE => {
                let message = parse_message(offset, &body).map_err(invalid)?;
                scan.tables.channel(message.channel_id)?;
                on_batch(&scan.tables, std::slice::from_ref(&message))?;
                *message_counts.entry(message.channel_id).or_default() += 1;
                scan.messages += 1;
            }
            op::CHUNK => {
                let messages = match read_chunk(&mut scan.tables, offset, &body) {
                    Ok(messages) => messages,
                    Err(reason) if skip_damaged => {
                        scan.damaged.push(damaged_chunk(offset, &body, reason));
                        continue;
                    }
                    Err(reason) => return Err(invalid(reason)),
                };
                for message in &messages {
                    scan.tables.channel(message.channel_id)?;
                }
                on_batch(&scan.tables, &messages)?;
                for message in &messages {
                    *message_counts.entry(message.channel_id).or_default() += 1;
                }
                chunk_offsets.insert(offset);
                scan.chunks += 1;
                scan.messages += messages.len() as u64;
            }
            op::METADATA => {
                if let Record::Metadata(metadata) = parse(opcode, offset, &body).map_err(invalid)? {
                    scan.tables.metadata.push(metadata);
                }
            }
            op::DATA_END => {
                let Record::DataEnd(end) = parse(opcode, offset, &body).map_err(invalid)? else {
                    return Err(invalid(format!("bad data end record at byte {offset}")));
                };
                let computed = std::mem::replace(&mut source.data_crc, crc32fast::Hasher::new()).finalize();
                if mode == Mode::Verify && end.data_section_crc != 0 && end.data_section_crc != computed {
                    return Err(invalid(format!(
                        "data section CRC is {computed:08x}, the data end record says {:08x}",
                        end.data_section_crc
                    )));
                }
                data_end = true;
            }
            op::STATISTICS => {
                if let Record::Statistics(statistics) = parse(opcode, offset, &body).map_err(invalid)? {
                    summary.statistics = Some(statistics);
                }
            }
            op::CHUNK_INDEX => {
                if let Record::ChunkIndex(index) = parse(opcode, offset, &body).map_err(invalid)? {
                    summary.chunk_index_offsets.push(index.chunk_start_offset);
                }
            }
            op::FOOTER => {
                let Record::Footer(footer) = parse(opcode, offset, &body).map_err(invalid)? else {
                    return Err(invalid(format!("bad footer record at byte {offset}")));
                };
                let mut magic = [0u8; 8];
                source.read_exact(&mut magic).map_err(invalid)?;
                if magic != MAGIC || source.offset != source.length {
                    return Err(invalid(
                        "the footer is not followed by the closing magic and the end of the file".into(),
                    ));
                }
                if !data_end {
                    return Err(invalid("the footer comes without a data end record".into()));
                }
                if mode == Mode::Verify {
                    let computed = std::mem::replace(&mut source.summary_crc, crc32fast::Hasher::new()).finalize();
                    verify_summary(&footer, computed, &summary, &chunk_offsets, &message_counts, scan)
                        .map_err(invalid)?;
                }
                return Ok(());
            }
            op::ATTACHMENT if mode == Mode::Verify => {
                return Err(invalid(format!("unexpected attachment record at byte {offset}")));
            }
            op::MESSAGE_INDEX | op::METADATA_INDEX | op::SUMMARY_OFFSET | op::ATTACHMENT_INDEX
                if mode == Mode::Verify =>
            {
                parse(opcode, offset, &body).map_err(invalid)?;
            }
            // Indexes outside verify, attachments and unknown records: not needed to read the
            // messages, skipped as the MCAP specification allows.
            _ => {}
        }
    }
}

fn verify_summary(
    footer: &mcap::records::Footer,
    summary_crc: u32,
    summary: &SummaryFacts,
    chunk_offsets: &BTreeSet<u64>,
    message_counts: &BTreeMap<u16, u64>,
    scan: &Scan,
) -> Result<(), String> {
    let first = summary.first_record.unwrap_or(0);
    if footer.summary_start != first {
        return Err(format!("the footer puts the summary at byte {}, it starts at {first}", footer.summary_start));
    }
    if footer.summary_crc != 0 && footer.summary_crc != summary_crc {
        return Err(format!("summary CRC is {summary_crc:08x}, the footer says {:08x}", footer.summary_crc));
    }
    let Some(statistics) = &summary.statistics else {
        return Err("the summary has no statistics record".into());
    };
    if statistics.message_count != scan.messages {
        return Err(format!(
            "statistics count {} messages, the file holds {}",
            statistics.message_count, scan.messages
        ));
    }
    if u64::from(statistics.chunk_count) != scan.chunks {
        return Err(format!("statistics count {} chunks, the file holds {}", statistics.chunk_count, scan.chunks));
    }
    for (channel, count) in message_counts {
        let listed = statistics.channel_message_counts.get(channel).copied().unwrap_or(0);
        if listed != *count {
            return Err(format!("statistics count {listed} messages on channel {channel}, the file holds {count}"));
        }
    }
    let indexed: BTreeSet<u64> = summary.chunk_index_offsets.iter().copied().collect();
    if indexed != *chunk_offsets || summary.chunk_index_offsets.len() != chunk_offsets.len() {
        return Err(format!(
            "the chunk indexes list {} chunks that do not match the {} chunks in the file",
            summary.chunk_index_offsets.len(),
            chunk_offsets.len()
        ));
    }
    Ok(())
}

/// Record a schema or channel; the summary section may repeat one, but not change it.
fn add_definition(tables: &mut Tables, record: Record<'_>, in_summary: bool) -> Result<(), String> {
    match record {
        Record::Schema { header, data } => {
            if header.id == 0 {
                return Err("a schema record has id 0".into());
            }
            let entry = SchemaEntry { name: header.name, encoding: header.encoding, data: data.into_owned() };
            match tables.schemas.get(&header.id) {
                Some(known)
                    if known.name != entry.name || known.encoding != entry.encoding || known.data != entry.data =>
                {
                    Err(format!("schema {} is defined twice, differently", header.id))
                }
                Some(_) => Ok(()),
                None if in_summary => {
                    Err(format!("the summary lists schema {} that the data never defined", header.id))
                }
                None => {
                    tables.schemas.insert(header.id, entry);
                    Ok(())
                }
            }
        }
        Record::Channel(channel) => {
            if channel.schema_id != 0 && !tables.schemas.contains_key(&channel.schema_id) {
                return Err(format!("channel {} refers to unknown schema {}", channel.topic, channel.schema_id));
            }
            let entry = ChannelEntry {
                schema_id: channel.schema_id,
                topic: channel.topic,
                message_encoding: channel.message_encoding,
                metadata: channel.metadata,
            };
            match tables.channels.get(&channel.id) {
                Some(known)
                    if known.schema_id != entry.schema_id
                        || known.topic != entry.topic
                        || known.message_encoding != entry.message_encoding
                        || known.metadata != entry.metadata =>
                {
                    Err(format!("channel {} is defined twice, differently", channel.id))
                }
                Some(_) => Ok(()),
                None if in_summary => {
                    Err(format!("the summary lists channel {} that the data never defined", entry.topic))
                }
                None => {
                    tables.channels.insert(channel.id, entry);
                    Ok(())
                }
            }
        }
        _ => Ok(()),
    }
}

fn parse_message(offset: u64, body: &[u8]) -> Result<RawMessage, String> {
    match parse(op::MESSAGE, offset, body)? {
        Record::Message { header, data } => Ok(RawMessage {
            channel_id: header.channel_id,
            sequence: header.sequence,
            log_time: header.log_time,
            publish_time: header.publish_time,
            data: data.into_owned(),
        }),
        _ => Err(format!("bad message record at byte {offset}")),
    }
}

/// Decompress and check one chunk; record its schemas and channels, return its messages.
/// What a skipped chunk covered: its bytes and, when its header still parses, the simulated
/// times of its messages.
fn damaged_chunk(offset: u64, body: &[u8], reason: String) -> String {
    let end = offset + 9 + body.len() as u64;
    let times = match parse(op::CHUNK, offset, body) {
        Ok(Record::Chunk { header, .. }) => format!(
            ", messages of t = {} to {}",
            header.message_start_time as f64 / 1e9,
            header.message_end_time as f64 / 1e9
        ),
        _ => String::new(),
    };
    format!("bytes {offset}..{end}{times} ({reason})")
}

fn read_chunk(tables: &mut Tables, offset: u64, body: &[u8]) -> Result<Vec<RawMessage>, String> {
    let Record::Chunk { header, data } = parse(op::CHUNK, offset, body)? else {
        return Err(format!("bad chunk record at byte {offset}"));
    };
    if header.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(format!("chunk at byte {offset} claims {} uncompressed bytes", header.uncompressed_size));
    }
    let content = match header.compression.as_str() {
        "" => data.into_owned(),
        "zstd" => {
            let mut content = Vec::new();
            zstd::stream::read::Decoder::with_buffer(&data[..])
                .and_then(|decoder| decoder.take(header.uncompressed_size + 1).read_to_end(&mut content))
                .map_err(|error| format!("chunk at byte {offset} does not decompress: {error}"))?;
            content
        }
        other => {
            return Err(format!("chunk at byte {offset} uses unsupported compression {other:?}"));
        }
    };
    if content.len() as u64 != header.uncompressed_size {
        return Err(format!(
            "chunk at byte {offset} holds {} bytes, its header says {}",
            content.len(),
            header.uncompressed_size
        ));
    }
    if header.uncompressed_crc != 0 && crc32fast::hash(&content) != header.uncompressed_crc {
        return Err(format!("chunk at byte {offset} fails its CRC"));
    }
    let mut messages = Vec::new();
    let mut rest = &content[..];
    while !rest.is_empty() {
        if rest.len() < 9 {
            return Err(format!("chunk at byte {offset} ends inside a record header"));
        }
        let opcode = rest[0];
        let mut length_bytes = [0u8; 8];
        length_bytes.copy_from_slice(&rest[1..9]);
        let length = u64::from_le_bytes(length_bytes);
        if length > (rest.len() - 9) as u64 {
            return Err(format!("chunk at byte {offset} ends inside a {} record", record_name(opcode)));
        }
        let (record_body, tail) = rest[9..].split_at(length as usize);
        rest = tail;
        match opcode {
            op::SCHEMA | op::CHANNEL => add_definition(tables, parse(opcode, offset, record_body)?, false)?,
            op::MESSAGE => messages.push(parse_message(offset, record_body)?),
            other => {
                return Err(format!("chunk at byte {offset} holds a {} record", record_name(other)));
            }
        }
    }
    Ok(messages)
}
