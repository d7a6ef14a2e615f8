//! Where the records of a run go: the model's [`RecordSink`] trait is implemented by the
//! segment writer (the log of a run) and by [`PayloadHash`] (the digest the regression goldens
//! keep).
//!
//! The payload hash covers the squirm channels (`/diagnostics`, `/particles`, `/obstacles`,
//! `/fields/<name>`) and not the Foxglove channels, which are computed from them. It is blake3
//! over the channels in topic order, each fed as its topic and the blake3 digest of its
//! payloads, each payload fed as its length (u64 LE) and its bytes: one channel's messages in
//! step order, whatever the interleaving with the others. So the hash of the records a run hands
//! to its sink and the hash of the log read back ([`PayloadHash::of_log`]) are the same number
//! when the log holds exactly what was written.

use std::collections::BTreeMap;

use super::{DIAGNOSTICS_TOPIC, FIELDS_TOPIC_PREFIX, OBSTACLES_TOPIC, PARTICLES_TOPIC, RunLog, payload};
use crate::simulation::records::{DiagnosticsRecord, FieldPlaneRecord, ObstaclesRecord, ParticlesRecord, RecordSink};

/// The payload hash of the records written to it (module documentation).
#[derive(Debug, Clone, Default)]
pub struct PayloadHash {
    channels: BTreeMap<String, blake3::Hasher>,
}

impl PayloadHash {
    pub fn new() -> Self {
        Self::default()
    }

    fn add(&mut self, topic: &str, bytes: &[u8]) {
        let channel = self.channels.entry(topic.to_string()).or_default();
        channel.update(&(bytes.len() as u64).to_le_bytes());
        channel.update(bytes);
    }

    pub fn finalize(&self) -> blake3::Hash {
        let mut hasher = blake3::Hasher::new();
        for (topic, channel) in &self.channels {
            hasher.update(topic.as_bytes());
            hasher.update(channel.finalize().as_bytes());
        }
        hasher.finalize()
    }

    /// The payload hash of a log read back: every record as the writer encodes it.
    pub fn of_log(log: &RunLog) -> blake3::Hash {
        let mut hash = PayloadHash::new();
        log.diagnostics.iter().for_each(|record| hash.add(DIAGNOSTICS_TOPIC, &payload(record)));
        log.particles.iter().for_each(|record| hash.add(PARTICLES_TOPIC, &payload(record)));
        log.obstacles.iter().for_each(|record| hash.add(OBSTACLES_TOPIC, &payload(record)));
        for (name, records) in &log.fields {
            let topic = format!("{FIELDS_TOPIC_PREFIX}{name}");
            records.iter().for_each(|record| hash.add(&topic, &payload(record)));
        }
        hash.finalize()
    }
}

impl RecordSink for PayloadHash {
    type Error = std::convert::Infallible;

    fn write_diagnostics(&mut self, record: &DiagnosticsRecord) -> Result<(), Self::Error> {
        self.add(DIAGNOSTICS_TOPIC, &payload(record));
        Ok(())
    }

    fn write_particles(&mut self, record: &ParticlesRecord) -> Result<(), Self::Error> {
        self.add(PARTICLES_TOPIC, &payload(record));
        Ok(())
    }

    fn write_obstacles(&mut self, record: &ObstaclesRecord) -> Result<(), Self::Error> {
        self.add(OBSTACLES_TOPIC, &payload(record));
        Ok(())
    }

    fn write_field(&mut self, record: &FieldPlaneRecord) -> Result<(), Self::Error> {
        self.add(&format!("{FIELDS_TOPIC_PREFIX}{}", record.name), &payload(record));
        Ok(())
    }
}
