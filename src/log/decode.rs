//! Messages decoded by their channel: squirm channels into their record types, Foxglove and
//! unknown JSON channels checked to be JSON; and the per-channel counts and step ranges of a
//! segment's report.

use super::framing::RawMessage;
use super::reader::{ChannelReport, SegmentReport};
use super::scan::{BatchError, ChannelEntry, Scan, Tables};
use super::{
    DIAGNOSTICS_SCHEMA, DIAGNOSTICS_TOPIC, FIELD_PLANE_SCHEMA, FIELDS_TOPIC_PREFIX, GRID_SCHEMA, GRID_TOPIC_PREFIX,
    OBSTACLES_SCHEMA, OBSTACLES_TOPIC, PARTICLES_SCHEMA, PARTICLES_TOPIC, SCENE_TOPIC, SCENE_UPDATE_SCHEMA,
};
use crate::simulation::records::{DiagnosticsRecord, FieldPlaneRecord, ObstaclesRecord, ParticlesRecord};
use std::collections::BTreeMap;
use std::path::Path;

/// A decoded message.
pub(super) enum Decoded {
    Diagnostics(DiagnosticsRecord),
    Particles(ParticlesRecord),
    Obstacles(ObstaclesRecord),
    Field(String, FieldPlaneRecord),
    /// A Foxglove or unknown channel: checked to be JSON, step unknown.
    Other,
}

impl Decoded {
    pub(super) fn step(&self) -> Option<u64> {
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
pub(super) fn decode_message(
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
    pub(super) fn parse<T: serde::de::DeserializeOwned>(data: &[u8]) -> Result<T, String> {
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
pub(super) struct ChannelCounts {
    pub(super) by_channel: BTreeMap<u16, (u64, Option<(u64, u64)>)>,
}

impl ChannelCounts {
    pub(super) fn add(&mut self, channel_id: u16, step: Option<u64>) {
        let entry = self.by_channel.entry(channel_id).or_insert((0, None));
        entry.0 += 1;
        if let Some(step) = step {
            entry.1 = Some(match entry.1 {
                None => (step, step),
                Some((first, last)) => (first.min(step), last.max(step)),
            });
        }
    }

    pub(super) fn report(&self, path: &Path, scan: &Scan) -> SegmentReport {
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
