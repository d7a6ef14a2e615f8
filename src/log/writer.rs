//! The segment writer: one MCAP file per `run` or `resume` with zstd-compressed chunks, chunk
//! and message indexes, summary and statistics, through the `mcap` crate.
//!
//! Layout of a segment: metadata records (`squirm`: version and resolved configuration;
//! `squirm.build`; `squirm.host`, the only place for wall-clock facts such as the thread
//! count), then a first chunk with every schema and channel and the messages of the segment's
//! first logged step (closed when the next step begins, so even a segment torn a moment later
//! declares its channels), then the message chunks. The declarations share a chunk with
//! messages because a chunk's `message_start_time` comes from its messages: a chunk of
//! declarations alone says 0, and Foxglove starts the timeline at the smallest chunk start, so
//! a resumed segment would appear to start at t = 0. [`SegmentWriter::flush`] closes the open chunk and syncs the file;
//! the run loop calls it at every checkpoint, so a crash loses only messages after the newest
//! checkpoint, which a resume writes again.

use super::foxglove;
use super::live::LiveView;
use super::{
    ChannelSchema, ChannelSequences, DIAGNOSTICS_SCHEMA, DIAGNOSTICS_TOPIC, FIELD_PLANE_SCHEMA, FIELDS_TOPIC_PREFIX,
    GRID_SCHEMA, GRID_TOPIC_PREFIX, LogError, OBSTACLES_SCHEMA, OBSTACLES_TOPIC, PARTICLES_SCHEMA, PARTICLES_TOPIC,
    SCENE_TOPIC, SCENE_UPDATE_SCHEMA, log_time_nanoseconds, payload,
};
use crate::geometry::BodyShape;
use crate::simulation::records::{DiagnosticsRecord, FieldPlaneRecord, ObstaclesRecord, ParticlesRecord, RecordSink};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions, Writer};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Uncompressed bytes after which the `mcap` writer closes a chunk on its own.
const CHUNK_BYTES: u64 = 4 * 1024 * 1024;

/// What goes into the segment's metadata records.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LogMetadata {
    /// The resolved configuration, as `run.toml` holds it.
    pub config_toml: String,
    /// squirm's version.
    pub version: String,
    /// Build facts (profile, target, source revision, ...).
    pub build: BTreeMap<String, String>,
    /// Facts about this process and machine (threads, host): never in a message payload.
    pub host_facts: BTreeMap<String, String>,
}

/// Which channels a segment has, and what the Foxglove scene needs to draw the bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelLayout {
    /// Field planes: one `/fields/<name>` channel each.
    pub plane_names: Vec<String>,
    /// Also write `/foxglove/scene` and `/foxglove/grid/<name>`.
    pub foxglove: bool,
    /// Squirmer radius, for the scene's spheres.
    pub squirmer_radius: f64,
    /// The shape of every obstacle, in the order of the `/obstacles` records.
    pub obstacle_shapes: Vec<BodyShape>,
}

/// One channel of the open segment.
struct Channel {
    topic: String,
    id: u16,
    next_sequence: u32,
}

/// Every channel of a layout with its schema, in declaration order: the segment's and the
/// live view's.
pub(crate) fn channel_topics(layout: &ChannelLayout) -> Vec<(String, ChannelSchema)> {
    let mut topics: Vec<(String, ChannelSchema)> = vec![
        (DIAGNOSTICS_TOPIC.to_string(), DIAGNOSTICS_SCHEMA),
        (PARTICLES_TOPIC.to_string(), PARTICLES_SCHEMA),
        (OBSTACLES_TOPIC.to_string(), OBSTACLES_SCHEMA),
    ];
    for name in &layout.plane_names {
        topics.push((format!("{FIELDS_TOPIC_PREFIX}{name}"), FIELD_PLANE_SCHEMA));
    }
    if layout.foxglove {
        topics.push((SCENE_TOPIC.to_string(), SCENE_UPDATE_SCHEMA));
        for name in &layout.plane_names {
            topics.push((format!("{GRID_TOPIC_PREFIX}{name}"), GRID_SCHEMA));
        }
    }
    topics
}

/// Writes one segment. Create it with [`SegmentWriter::create`], call the `write_*` methods
/// in step order, [`SegmentWriter::flush`] at checkpoints and [`SegmentWriter::finish`] at the
/// end. Dropped without `finish` (an error unwinding the run), the `mcap` writer still writes
/// the summary on a best-effort basis.
pub struct SegmentWriter {
    path: PathBuf,
    mcap: Writer<BufWriter<File>>,
    /// A second handle on the file, to sync it at flushes.
    sync_handle: File,
    layout: ChannelLayout,
    channels: Vec<Channel>,
    /// Index into `channels` by topic.
    by_topic: BTreeMap<String, usize>,
    /// Sequences of channels this segment does not have, carried through unchanged.
    carried: ChannelSequences,
    first_chunk: FirstChunk,
    /// Where every written message is also sent (`--live`).
    live: Option<Arc<LiveView>>,
}

/// Where the segment's first chunk stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FirstChunk {
    /// It holds the declarations alone: it must not be closed yet.
    Declarations,
    /// It also holds the messages of this step.
    Step(u64),
    /// It is closed.
    Closed,
}

impl SegmentWriter {
    /// Create the segment at `path` (its folder is created if missing; an existing file is
    /// never overwritten), write the metadata and declare every channel of `layout`, counting
    /// each channel's sequence on from `start`.
    pub fn create(
        path: &Path,
        metadata: &LogMetadata,
        layout: &ChannelLayout,
        start: &ChannelSequences,
    ) -> Result<SegmentWriter, LogError> {
        check_layout(path, layout)?;
        if let Some(parent) = path.parent().filter(|parent| !parent.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|error| LogError::io(parent, "create the log folder", error))?;
        }
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|error| LogError::io(path, "create the log segment", error))?;
        let sync_handle = file.try_clone().map_err(|error| LogError::io(path, "open the log segment", error))?;
        let mcap = segment_options(&metadata.version)
            .create(BufWriter::new(file))
            .map_err(|error| LogError::mcap(path, error))?;
        let mut writer = SegmentWriter {
            path: path.to_path_buf(),
            mcap,
            sync_handle,
            layout: layout.clone(),
            channels: Vec::new(),
            by_topic: BTreeMap::new(),
            carried: start.clone(),
            first_chunk: FirstChunk::Declarations,
            live: None,
        };
        writer.write_metadata(metadata)?;
        writer.declare_channels(start)?;
        Ok(writer)
    }

    /// Also send every message written from now on to `live`, after it is in the segment.
    pub fn mirror_to(&mut self, live: Arc<LiveView>) {
        self.live = Some(live);
    }

    /// The segment's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn write_metadata(&mut self, metadata: &LogMetadata) -> Result<(), LogError> {
        let run = BTreeMap::from([
            ("version".to_string(), metadata.version.clone()),
            ("config".to_string(), metadata.config_toml.clone()),
        ]);
        for (name, entries) in
            [("squirm", &run), ("squirm.build", &metadata.build), ("squirm.host", &metadata.host_facts)]
        {
            self.mcap
                .write_metadata(&Metadata { name: name.to_string(), metadata: entries.clone() })
                .map_err(|error| LogError::mcap(&self.path, error))?;
        }
        Ok(())
    }

    fn declare_channels(&mut self, start: &ChannelSequences) -> Result<(), LogError> {
        let topics = channel_topics(&self.layout);
        let mut schema_ids: BTreeMap<&str, u16> = BTreeMap::new();
        for (topic, schema) in topics {
            let schema_id = match schema_ids.get(schema.name) {
                Some(id) => *id,
                None => {
                    let id = self
                        .mcap
                        .add_schema(schema.name, "jsonschema", schema.bytes)
                        .map_err(|error| LogError::mcap(&self.path, error))?;
                    schema_ids.insert(schema.name, id);
                    id
                }
            };
            let id = self
                .mcap
                .add_channel(schema_id, &topic, "json", &BTreeMap::new())
                .map_err(|error| LogError::mcap(&self.path, error))?;
            self.by_topic.insert(topic.clone(), self.channels.len());
            self.channels.push(Channel { next_sequence: start.next(&topic), topic, id });
        }
        Ok(())
    }

    /// Log one `/diagnostics` record.
    pub fn write_diagnostics(&mut self, record: &DiagnosticsRecord) -> Result<(), LogError> {
        let mut check = FiniteCheck::new(&self.path, DIAGNOSTICS_TOPIC, record.step);
        check.value("time", record.time);
        check.value("kinetic_energy", record.kinetic_energy);
        check.value("max_divergence", record.max_divergence);
        check.value("cfl", record.cfl);
        check.vector("mean_velocity", &record.mean_velocity);
        check.finish()?;
        let bytes = payload(record);
        self.emit(DIAGNOSTICS_TOPIC, record.step, record.time, &bytes)
    }

    /// Log one `/particles` record and, with Foxglove on, the scene's `squirmers` entity.
    pub fn write_particles(&mut self, record: &ParticlesRecord) -> Result<(), LogError> {
        let mut check = FiniteCheck::new(&self.path, PARTICLES_TOPIC, record.step);
        check.value("time", record.time);
        for (index, particle) in record.particles.iter().enumerate() {
            for (name, vector) in [
                ("position", &particle.position),
                ("orientation", &particle.orientation),
                ("velocity", &particle.velocity),
                ("angular_velocity", &particle.angular_velocity),
                ("force_hydro", &particle.force_hydro),
                ("torque_hydro", &particle.torque_hydro),
                ("force_collision", &particle.force_collision),
                ("torque_collision", &particle.torque_collision),
            ] {
                check.indexed_vector("particles", index, name, vector);
            }
        }
        check.finish()?;
        let bytes = payload(record);
        self.emit(PARTICLES_TOPIC, record.step, record.time, &bytes)?;
        if self.layout.foxglove {
            let log_time = self.log_time(PARTICLES_TOPIC, record.step, record.time)?;
            let scene = foxglove::particles_scene(record, self.layout.squirmer_radius, log_time);
            self.emit(SCENE_TOPIC, record.step, record.time, &scene)?;
        }
        Ok(())
    }

    /// Log one `/obstacles` record and, with Foxglove on, the scene's `obstacles` entity.
    pub fn write_obstacles(&mut self, record: &ObstaclesRecord) -> Result<(), LogError> {
        let mut check = FiniteCheck::new(&self.path, OBSTACLES_TOPIC, record.step);
        check.value("time", record.time);
        for (index, obstacle) in record.obstacles.iter().enumerate() {
            for (name, vector) in [
                ("position", &obstacle.position),
                ("velocity", &obstacle.velocity),
                ("angular_velocity", &obstacle.angular_velocity),
                ("force_hydro", &obstacle.force_hydro),
                ("torque_hydro", &obstacle.torque_hydro),
                ("force_collision", &obstacle.force_collision),
                ("torque_collision", &obstacle.torque_collision),
            ] {
                check.indexed_vector("obstacles", index, name, vector);
            }
            check.indexed_vector("obstacles", index, "quaternion", &obstacle.quaternion);
        }
        check.finish()?;
        if self.layout.foxglove && record.obstacles.len() != self.layout.obstacle_shapes.len() {
            return Err(self.bad_record(
                OBSTACLES_TOPIC,
                record.step,
                format!(
                    "{} obstacles, but the channel layout draws {}",
                    record.obstacles.len(),
                    self.layout.obstacle_shapes.len()
                ),
            ));
        }
        let bytes = payload(record);
        self.emit(OBSTACLES_TOPIC, record.step, record.time, &bytes)?;
        if self.layout.foxglove {
            let log_time = self.log_time(OBSTACLES_TOPIC, record.step, record.time)?;
            let scene = foxglove::obstacles_scene(record, &self.layout.obstacle_shapes, log_time);
            self.emit(SCENE_TOPIC, record.step, record.time, &scene)?;
        }
        Ok(())
    }

    /// Log one field plane on `/fields/<name>` and, with Foxglove on, `/foxglove/grid/<name>`.
    /// The plane must be in the layout and each array must hold `size[0] * size[1]` finite
    /// values.
    pub fn write_field(&mut self, record: &FieldPlaneRecord) -> Result<(), LogError> {
        let topic = format!("{FIELDS_TOPIC_PREFIX}{}", record.name);
        if !self.by_topic.contains_key(&topic) {
            return Err(self.bad_record(
                &topic,
                record.step,
                format!("plane {:?} is not in the channel layout", record.name),
            ));
        }
        let mut check = FiniteCheck::new(&self.path, &topic, record.step);
        check.value("time", record.time);
        check.value("coordinate", record.coordinate);
        check.vector("origin", &record.origin);
        check.value("spacing", record.spacing);
        check.finish()?;
        self.check_plane_arrays(&topic, record)?;
        let bytes = payload(record);
        self.emit(&topic, record.step, record.time, &bytes)?;
        if self.layout.foxglove {
            let log_time = self.log_time(&topic, record.step, record.time)?;
            let grid = foxglove::plane_grid(record, log_time);
            let grid_topic = format!("{GRID_TOPIC_PREFIX}{}", record.name);
            self.emit(&grid_topic, record.step, record.time, &grid)?;
        }
        Ok(())
    }

    /// Check that a plane's arrays fit its size and hold finite values only.
    fn check_plane_arrays(&self, topic: &str, record: &FieldPlaneRecord) -> Result<(), LogError> {
        let expected = record.size[0] as usize * record.size[1] as usize;
        for (name, values) in
            [("u", &record.u), ("v", &record.v), ("w", &record.w), ("p", &record.p), ("solid", &record.solid)]
        {
            if values.len() != expected {
                let reason = format!("{name} holds {} values, size {:?} needs {expected}", values.len(), record.size);
                return Err(self.bad_record(topic, record.step, reason));
            }
            let mut check = FiniteCheck::new(&self.path, topic, record.step);
            if let Some(index) = values.iter().position(|value| !value.is_finite()) {
                check.value(&format!("{name}[{index}]"), values[index]);
            }
            check.finish()?;
        }
        Ok(())
    }

    fn bad_record(&self, topic: &str, step: u64, reason: String) -> LogError {
        LogError::BadRecord { path: self.path.clone(), topic: topic.to_string(), step, reason }
    }

    fn log_time(&self, topic: &str, step: u64, time: f64) -> Result<u64, LogError> {
        log_time_nanoseconds(time).ok_or_else(|| {
            self.bad_record(topic, step, format!("time {time} is outside 0 <= time < 1.8e10, the range of a log time"))
        })
    }

    fn emit(&mut self, topic: &str, step: u64, time: f64, payload: &[u8]) -> Result<(), LogError> {
        let log_time = self.log_time(topic, step, time)?;
        match self.first_chunk {
            FirstChunk::Declarations => self.first_chunk = FirstChunk::Step(step),
            FirstChunk::Step(first) if first != step => self.flush()?,
            FirstChunk::Step(_) | FirstChunk::Closed => {}
        }
        let Some(&index) = self.by_topic.get(topic) else {
            return Err(self.bad_record(topic, step, "no such channel in this segment".into()));
        };
        let channel = &mut self.channels[index];
        let header =
            MessageHeader { channel_id: channel.id, sequence: channel.next_sequence, log_time, publish_time: log_time };
        channel.next_sequence = channel.next_sequence.wrapping_add(1);
        self.mcap.write_to_known_channel(&header, payload).map_err(|error| LogError::mcap(&self.path, error))?;
        if let Some(live) = &self.live {
            live.publish(topic, log_time, payload);
        }
        Ok(())
    }

    /// Close the open chunk and sync the file, so that everything logged so far survives a
    /// crash. Call it at every checkpoint. Before the first message there is nothing to lose,
    /// and the declarations wait in the open chunk for it.
    pub fn flush(&mut self) -> Result<(), LogError> {
        if self.first_chunk != FirstChunk::Declarations {
            self.mcap.flush().map_err(|error| LogError::mcap(&self.path, error))?;
            self.first_chunk = FirstChunk::Closed;
        }
        self.sync_handle.sync_data().map_err(|error| LogError::io(&self.path, "sync the log segment", error))
    }

    /// The next sequence number of every channel, for the checkpoint.
    pub fn sequences(&self) -> ChannelSequences {
        let mut sequences = self.carried.clone();
        for channel in &self.channels {
            sequences.set(&channel.topic, channel.next_sequence);
        }
        sequences
    }

    /// Write the summary (schemas, channels, statistics, chunk and metadata indexes) and the
    /// footer, and sync the file.
    pub fn finish(mut self) -> Result<(), LogError> {
        self.mcap.finish().map_err(|error| LogError::mcap(&self.path, error))?;
        let file = self
            .mcap
            .into_inner()
            .into_inner()
            .map_err(|error| LogError::io(&self.path, "write the log segment", error.into_error()))?;
        file.sync_all().map_err(|error| LogError::io(&self.path, "sync the log segment", error))
    }
}

/// The `mcap` options of every segment, also used by the repair: zstd chunks at the default
/// level, compressed on the calling thread (no worker threads taken from the solver), with all
/// indexes, statistics and CRCs.
pub(crate) fn segment_options(version: &str) -> WriteOptions {
    WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_threads(0)
        .chunk_size(Some(CHUNK_BYTES))
        .library(format!("squirm {version}, {}", mcap::LIBRARY_IDENTIFIER))
}

fn check_layout(path: &Path, layout: &ChannelLayout) -> Result<(), LogError> {
    let bad = |reason: String| LogError::BadLayout { path: path.to_path_buf(), reason };
    let mut seen = std::collections::BTreeSet::new();
    for name in &layout.plane_names {
        if name.is_empty() || name.contains('/') || name.chars().any(char::is_whitespace) {
            return Err(bad(format!("plane name {name:?} must be non-empty, without '/' or spaces")));
        }
        if !seen.insert(name) {
            return Err(bad(format!("plane name {name:?} appears twice")));
        }
    }
    if layout.foxglove && !(layout.squirmer_radius.is_finite() && layout.squirmer_radius > 0.0) {
        return Err(bad(format!("squirmer radius {} must be a finite positive number", layout.squirmer_radius)));
    }
    Ok(())
}

/// Collects the first non-finite value of a record, with the path of its field.
struct FiniteCheck<'a> {
    path: &'a Path,
    topic: &'a str,
    step: u64,
    failure: Option<(String, f64)>,
}

impl<'a> FiniteCheck<'a> {
    fn new(path: &'a Path, topic: &'a str, step: u64) -> Self {
        FiniteCheck { path, topic, step, failure: None }
    }

    fn value(&mut self, field: &str, value: f64) {
        if self.failure.is_none() && !value.is_finite() {
            self.failure = Some((field.to_string(), value));
        }
    }

    fn vector(&mut self, field: &str, values: &[f64]) {
        if self.failure.is_none()
            && let Some(component) = values.iter().position(|value| !value.is_finite())
        {
            self.failure = Some((format!("{field}[{component}]"), values[component]));
        }
    }

    fn indexed_vector(&mut self, list: &str, index: usize, field: &str, values: &[f64]) {
        if self.failure.is_none()
            && let Some(component) = values.iter().position(|value| !value.is_finite())
        {
            self.failure = Some((format!("{list}[{index}].{field}[{component}]"), values[component]));
        }
    }

    fn finish(self) -> Result<(), LogError> {
        match self.failure {
            None => Ok(()),
            Some((field, value)) => Err(LogError::NonFinite {
                path: self.path.to_path_buf(),
                topic: self.topic.to_string(),
                step: self.step,
                field,
                value,
            }),
        }
    }
}

/// The writer is where the output schedule's records go in a run.
impl RecordSink for SegmentWriter {
    type Error = LogError;

    fn write_diagnostics(&mut self, record: &DiagnosticsRecord) -> Result<(), LogError> {
        SegmentWriter::write_diagnostics(self, record)
    }

    fn write_particles(&mut self, record: &ParticlesRecord) -> Result<(), LogError> {
        SegmentWriter::write_particles(self, record)
    }

    fn write_obstacles(&mut self, record: &ObstaclesRecord) -> Result<(), LogError> {
        SegmentWriter::write_obstacles(self, record)
    }

    fn write_field(&mut self, record: &FieldPlaneRecord) -> Result<(), LogError> {
        SegmentWriter::write_field(self, record)
    }
}
