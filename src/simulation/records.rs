//! The model's output vocabulary: one record per channel, mirroring the JSON Schemas in
//! `schemas/`, and the [`RecordSink`] trait they leave the model through. These are plain
//! numbers: the observer (`observe`) fills them from the state, the log writer serializes them,
//! and replay reads them back. Vectors are `[f64; 3]`; serde_json with `float_roundtrip` writes
//! them in shortest round-trip form, so they read back bitwise.
//!
//! A field plane holds its samples as `Vec<f64>`; only its serde representation is base64 of
//! little-endian f64 (as Foxglove's own grid schema has it), so the model never encodes and the
//! log's readers never decode by hand.

use serde::{Deserialize, Serialize};

use crate::geometry::Axis;

/// Receives the records of a run, channel by channel: the log's segment writer and its payload
/// hash implement it.
pub trait RecordSink {
    type Error;
    fn write_diagnostics(&mut self, record: &DiagnosticsRecord) -> Result<(), Self::Error>;
    fn write_particles(&mut self, record: &ParticlesRecord) -> Result<(), Self::Error>;
    fn write_obstacles(&mut self, record: &ObstaclesRecord) -> Result<(), Self::Error>;
    fn write_field(&mut self, record: &FieldPlaneRecord) -> Result<(), Self::Error>;
}

/// `/diagnostics`: global health of the flow at one logged step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiagnosticsRecord {
    pub step: u64,
    pub time: f64,
    /// 0.5 * integral of u.u over the box.
    pub kinetic_energy: f64,
    /// max over cells of |div u| after the step.
    pub max_divergence: f64,
    /// dt * max(|u|+|v|+|w|) / dx.
    pub cfl: f64,
    /// Number of pairs in collision contact (within d_c) at the end of the step.
    pub contacts: u64,
    /// Box-averaged velocity.
    pub mean_velocity: [f64; 3],
    /// Implicit coupling: fluid responses computed in the step (0 in the explicit scheme; absent
    /// in logs written before it was logged).
    #[serde(default)]
    pub coupling_iterations: u32,
    /// Implicit coupling: largest point mismatch |U + omega x r + u_a - u| left at the end of
    /// the iteration, before Eqs. (27)-(28) correct it.
    #[serde(default)]
    pub coupling_residual: f64,
}

/// One squirmer in a `/particles` message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleRecord {
    pub id: u32,
    /// Centre, wrapped into the box along periodic axes.
    pub position: [f64; 3],
    /// Unit swimming direction e (body z axis).
    pub orientation: [f64; 3],
    pub velocity: [f64; 3],
    pub angular_velocity: [f64; 3],
    /// F_H of Eq. (10).
    pub force_hydro: [f64; 3],
    /// T_H of Eq. (11).
    pub torque_hydro: [f64; 3],
    /// F_C: sum of the Eq. (4) forces on this particle, averaged over the collision sub-steps.
    pub force_collision: [f64; 3],
    pub torque_collision: [f64; 3],
}

/// `/particles`: every squirmer at one logged step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesRecord {
    pub step: u64,
    pub time: f64,
    pub particles: Vec<ParticleRecord>,
}

/// One rigid obstacle in an `/obstacles` message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleRecord {
    pub id: u32,
    /// "sphere" | "cylinder" | "wedge".
    pub shape: String,
    pub position: [f64; 3],
    /// Body-to-lab rotation as a unit quaternion (w, x, y, z).
    pub quaternion: [f64; 4],
    pub velocity: [f64; 3],
    pub angular_velocity: [f64; 3],
    pub force_hydro: [f64; 3],
    pub torque_hydro: [f64; 3],
    pub force_collision: [f64; 3],
    pub torque_collision: [f64; 3],
}

/// `/obstacles`: every obstacle at one logged step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstaclesRecord {
    pub step: u64,
    pub time: f64,
    pub obstacles: Vec<ObstacleRecord>,
}

/// `/fields/<name>`: velocity, pressure and solid mask sampled on one plane at its coordinate
/// (`simulation::observe::field_planes` says how). Arrays are row-major with the first in-plane
/// axis fastest (`index = i + rows_first * j`); on the wire each is base64 of little-endian f64.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldPlaneRecord {
    pub step: u64,
    pub time: f64,
    /// The plane's name from `[[output.planes]]`.
    pub name: String,
    /// Normal axis of the plane: "x", "y" or "z".
    pub normal: Axis,
    /// Coordinate of the plane along its normal, where it was sampled (the configured one, or
    /// the outermost cell centre next to a bounded z boundary).
    pub coordinate: f64,
    /// Number of samples along the first and second in-plane axes (x,y for a z plane; x,z for a
    /// y plane; y,z for an x plane).
    pub size: [u32; 2],
    /// Coordinates of sample (0, 0).
    pub origin: [f64; 3],
    /// Sample spacing (= dx).
    pub spacing: f64,
    /// Cell-centred velocity components.
    #[serde(with = "base64_f64s")]
    pub u: Vec<f64>,
    #[serde(with = "base64_f64s")]
    pub v: Vec<f64>,
    #[serde(with = "base64_f64s")]
    pub w: Vec<f64>,
    /// Pressure.
    #[serde(with = "base64_f64s")]
    pub p: Vec<f64>,
    /// Solid mask (1 inside a squirmer or obstacle at the sample point, else 0).
    #[serde(with = "base64_f64s")]
    pub solid: Vec<f64>,
}

/// Field arrays travel as base64 of little-endian f64 (as Foxglove's own grid schema does).
pub fn encode_f64s(values: &[f64]) -> String {
    use base64::Engine;
    let mut bytes = Vec::with_capacity(values.len() * 8);
    for value in values {
        bytes.extend_from_slice(&value.to_le_bytes());
    }
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// Inverse of [`encode_f64s`]; `None` when the text is not base64 of a whole number of f64.
fn decode_f64s(text: &str) -> Option<Vec<f64>> {
    use base64::Engine;
    let bytes = base64::engine::general_purpose::STANDARD.decode(text).ok()?;
    if !bytes.len().is_multiple_of(8) {
        return None;
    }
    Some(bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("chunk of 8"))).collect())
}

/// The serde representation of a field array: a base64 string of its little-endian f64 bytes.
mod base64_f64s {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(values: &[f64], serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&super::encode_f64s(values))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<f64>, D::Error> {
        let text = String::deserialize(deserializer)?;
        super::decode_f64s(&text).ok_or_else(|| serde::de::Error::custom("not base64 of little-endian f64 values"))
    }
}
