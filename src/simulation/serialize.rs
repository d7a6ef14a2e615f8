//! Canonical byte form of the [`State`]: named parts in a fixed order, every number as its raw
//! little-endian bits. The state hash (`checkpoint::state_hash`) and checkpoints are built on it; per-part digests
//! name what differs when two states do not match. What the configuration determines (grid,
//! collocation point offsets and volumes, body kinds) is rebuilt from it, not stored.

use crate::config::Config;
use crate::coupling::{self, HISTORY, History};
use crate::geometry::Vector;
use crate::grid::{Field, VectorField};

use super::{Simulation, State};

/// Part names, in serialization order.
pub const PART_NAMES: [&str; 5] = ["clock", "velocity", "pressure", "previous_convection", "bodies"];

/// The part after [`PART_NAMES`] that only a state with a coupling history has (the implicit
/// coupling's, `coupling::History`), so that the states of the explicit coupling, and of runs
/// before the history existed, keep their bytes and hashes.
pub const COUPLING_HISTORY_PART: &str = "coupling_history";

/// Where canonical parts go: each announced by its name and length, then its bytes in pieces
/// ([`write_parts`] hands over at most 64 KiB at a time). The state hash and the checkpoint
/// writer consume the state this way, so no byte copy of the state (56 bytes per cell) is ever
/// held (issue 13: it was the peak of a run's memory, at the final checkpoint).
pub trait PartSink {
    fn begin_part(&mut self, name: &str, length: u64);
    fn write(&mut self, bytes: &[u8]);
    /// A whole part at once.
    fn part(&mut self, name: &str, bytes: &[u8]) {
        self.begin_part(name, bytes.len() as u64);
        self.write(bytes);
    }
}

/// Largest piece [`write_parts`] hands to a sink: big enough for blake3's SIMD and zstd, small
/// enough to stay in cache.
const PIECE_BYTES: usize = 1 << 16;

/// Little-endian encoding of the numbers of one part, to a [`PartSink`] or to a length count.
trait Encode {
    fn bytes(&mut self, bytes: &[u8]);
    fn f64s(&mut self, values: &[f64]);
    fn u64(&mut self, value: u64) {
        self.bytes(&value.to_le_bytes());
    }
    fn f64(&mut self, value: f64) {
        self.bytes(&value.to_le_bytes());
    }
    fn field(&mut self, field: &Field) {
        for n in field.shape {
            self.u64(n as u64);
        }
        self.f64s(&field.data);
    }
}

/// Counts the bytes a part will have, without encoding them.
struct Length(u64);

impl Encode for Length {
    fn bytes(&mut self, bytes: &[u8]) {
        self.0 += bytes.len() as u64;
    }
    fn f64s(&mut self, values: &[f64]) {
        self.0 += 8 * values.len() as u64;
    }
}

/// Gathers the encoded bytes into pieces of [`PIECE_BYTES`] and hands them to a sink, so the
/// sink sees few large writes whether a part holds fields or many small body vectors.
struct ToSink<'a> {
    sink: &'a mut dyn PartSink,
    piece: Vec<u8>,
}

impl ToSink<'_> {
    fn flush(&mut self) {
        if !self.piece.is_empty() {
            self.sink.write(&self.piece);
            self.piece.clear();
        }
    }
}

impl Encode for ToSink<'_> {
    fn bytes(&mut self, bytes: &[u8]) {
        if self.piece.len() + bytes.len() > PIECE_BYTES {
            self.flush();
        }
        self.piece.extend_from_slice(bytes);
    }
    fn f64s(&mut self, mut values: &[f64]) {
        while !values.is_empty() {
            let room = (PIECE_BYTES - self.piece.len()) / 8;
            if room == 0 {
                self.flush();
                continue;
            }
            let (now, later) = values.split_at(room.min(values.len()));
            self.piece.extend(now.iter().flat_map(|value| value.to_le_bytes()));
            values = later;
        }
    }
}

fn clock(state: &State, out: &mut dyn Encode) {
    out.u64(state.step);
    out.f64(state.time);
    out.u64(state.contacts);
}

fn velocity(state: &State, out: &mut dyn Encode) {
    for component in &state.fluid.velocity.components {
        out.field(component);
    }
}

fn pressure(state: &State, out: &mut dyn Encode) {
    out.field(&state.fluid.pressure);
}

fn previous_convection(state: &State, out: &mut dyn Encode) {
    match &state.fluid.previous_convection {
        None => out.u64(0),
        Some(convection) => {
            out.u64(1);
            for component in &convection.components {
                out.field(component);
            }
        }
    }
}

fn bodies(state: &State, out: &mut dyn Encode) {
    out.u64(state.bodies.len() as u64);
    for body in &state.bodies {
        let rigid = &body.rigid;
        out.f64s(&rigid.position);
        out.f64s(&rigid.quaternion);
        out.f64s(&rigid.velocity);
        out.f64s(&rigid.angular_velocity);
        let loads = &body.loads;
        for vector in [loads.force_hydro, loads.torque_hydro, loads.force_collision, loads.torque_collision] {
            out.f64s(&vector);
        }
        out.u64(body.lambda.len() as u64);
        for lambda in &body.lambda {
            out.f64s(lambda);
        }
    }
}

/// The differences count, then per difference its length and the two vectors.
fn coupling_history(state: &State, out: &mut dyn Encode) {
    let differences = &state.coupling_history.differences;
    out.u64(differences.len() as u64);
    for (iterates, steps) in differences {
        out.u64(iterates.len() as u64);
        out.f64s(iterates);
        out.f64s(steps);
    }
}

/// Writes one part of a state.
type PartEncoder = fn(&State, &mut dyn Encode);

/// Encoders of the parts, in [`PART_NAMES`] order.
const PART_ENCODERS: [PartEncoder; 5] = [clock, velocity, pressure, previous_convection, bodies];

/// The names and encoders of a state's parts: [`PART_NAMES`], then the coupling history's if
/// it has one.
fn parts_of(state: &State) -> Vec<(&'static str, PartEncoder)> {
    let mut parts: Vec<_> = PART_NAMES.into_iter().zip(PART_ENCODERS).collect();
    if !state.coupling_history.differences.is_empty() {
        parts.push((COUPLING_HISTORY_PART, coupling_history));
    }
    parts
}

/// Feed the canonical parts of a state to `sink`, in [`parts_of`] order, a piece at a time.
pub fn write_parts(state: &State, sink: &mut dyn PartSink) {
    let mut piece = Vec::with_capacity(PIECE_BYTES);
    for (name, encode) in parts_of(state) {
        let mut length = Length(0);
        encode(state, &mut length);
        sink.begin_part(name, length.0);
        let mut out = ToSink { sink, piece: std::mem::take(&mut piece) };
        encode(state, &mut out);
        out.flush();
        piece = out.piece;
    }
}

/// Collects every part into its own buffer.
struct Collect(Vec<Vec<u8>>);

impl PartSink for Collect {
    fn begin_part(&mut self, _name: &str, length: u64) {
        self.0.push(Vec::with_capacity(length as usize));
    }
    fn write(&mut self, bytes: &[u8]) {
        self.0.last_mut().expect("a part has begun").extend_from_slice(bytes);
    }
}

/// The canonical parts of a state as byte buffers, in [`write_parts`] order (a copy of the
/// whole state: for comparing states part by part and for restart tests; hashing and
/// checkpoints use [`write_parts`]).
pub fn state_parts(state: &State) -> Vec<(&'static str, Vec<u8>)> {
    let names: Vec<&'static str> = parts_of(state).into_iter().map(|(name, _)| name).collect();
    let mut parts = Collect(Vec::with_capacity(names.len()));
    write_parts(state, &mut parts);
    names.into_iter().zip(parts.0).collect()
}

/// Reader over one part; every read is bounds-checked.
struct Reader<'a> {
    bytes: &'a [u8],
    part: &'static str,
}

/// A reader over part `index` of `parts`.
fn part(parts: &[(String, Vec<u8>)], index: usize) -> Reader<'_> {
    Reader { bytes: &parts[index].1, part: PART_NAMES.get(index).copied().unwrap_or(COUPLING_HISTORY_PART) }
}

impl Reader<'_> {
    fn take(&mut self, count: usize) -> Result<&[u8], String> {
        if self.bytes.len() < count {
            return Err(format!("state part `{}` is shorter than its content", self.part));
        }
        let (head, rest) = self.bytes.split_at(count);
        self.bytes = rest;
        Ok(head)
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    fn vector(&mut self) -> Result<Vector, String> {
        Ok([self.f64()?, self.f64()?, self.f64()?])
    }
    fn field_into(&mut self, field: &mut Field) -> Result<(), String> {
        for n in field.shape {
            if self.u64()? != n as u64 {
                return Err(format!("state part `{}` has a field of another shape than run.toml gives", self.part));
            }
        }
        let bytes = self.take(field.data.len() * 8)?;
        for (value, chunk) in field.data.iter_mut().zip(bytes.chunks_exact(8)) {
            *value = f64::from_le_bytes(chunk.try_into().expect("8 bytes"));
        }
        Ok(())
    }
    fn finish(&self) -> Result<(), String> {
        if self.bytes.is_empty() { Ok(()) } else { Err(format!("state part `{}` has trailing bytes", self.part)) }
    }
}

/// Rebuild a simulation from its configuration and canonical parts (as [`write_parts`] wrote
/// them), freeing each field part once it is in the state, so a resume holds at most the
/// parts not yet read beside the state. The error says which part does not fit.
pub fn restore(config: &Config, mut parts: Vec<(String, Vec<u8>)>) -> Result<Simulation, String> {
    let mut simulation = Simulation::new(config).map_err(|e| e.to_string())?;
    let names: Vec<&str> = parts.iter().map(|(name, _)| name.as_str()).collect();
    let with_history: Vec<&str> = PART_NAMES.iter().copied().chain([COUPLING_HISTORY_PART]).collect();
    if names != PART_NAMES && names != with_history {
        return Err(format!(
            "state parts are {names:?}, expected {PART_NAMES:?}, then `{COUPLING_HISTORY_PART}` or not"
        ));
    }
    let state = &mut simulation.state;
    let mut clock = part(&parts, 0);
    state.step = clock.u64()?;
    state.time = clock.f64()?;
    state.contacts = clock.u64()?;
    clock.finish()?;
    let mut velocity = part(&parts, 1);
    for component in &mut state.fluid.velocity.components {
        velocity.field_into(component)?;
    }
    velocity.finish()?;
    parts[1].1 = Vec::new();
    let mut pressure = part(&parts, 2);
    pressure.field_into(&mut state.fluid.pressure)?;
    pressure.finish()?;
    parts[2].1 = Vec::new();
    let mut previous = part(&parts, 3);
    state.fluid.previous_convection = match previous.u64()? {
        0 => None,
        1 => {
            let mut convection = VectorField::zeros(&simulation.grid);
            for component in &mut convection.components {
                previous.field_into(component)?;
            }
            Some(convection)
        }
        other => return Err(format!("state part `previous_convection` has flag {other}")),
    };
    previous.finish()?;
    parts[3].1 = Vec::new();
    let mut bodies = part(&parts, 4);
    let count = bodies.u64()?;
    if count != state.bodies.len() as u64 {
        return Err(format!("state has {count} bodies, run.toml gives {}", state.bodies.len()));
    }
    for body in &mut state.bodies {
        let rigid = &mut body.rigid;
        rigid.position = bodies.vector()?;
        rigid.quaternion = [bodies.f64()?, bodies.f64()?, bodies.f64()?, bodies.f64()?];
        rigid.velocity = bodies.vector()?;
        rigid.angular_velocity = bodies.vector()?;
        let loads = &mut body.loads;
        loads.force_hydro = bodies.vector()?;
        loads.torque_hydro = bodies.vector()?;
        loads.force_collision = bodies.vector()?;
        loads.torque_collision = bodies.vector()?;
        let points = bodies.u64()?;
        if points != body.lambda.len() as u64 {
            return Err(format!(
                "a body has {points} collocation points in the state, {} from run.toml",
                body.lambda.len()
            ));
        }
        for lambda in &mut body.lambda {
            *lambda = bodies.vector()?;
        }
    }
    bodies.finish()?;
    if parts.len() > PART_NAMES.len() {
        state.coupling_history = read_coupling_history(&mut part(&parts, PART_NAMES.len()), &state.bodies)?;
    }
    Ok(simulation)
}

/// The coupling history of a state of `bodies`: at most `coupling::HISTORY` differences, each
/// of two vectors of the bodies' unknowns.
fn read_coupling_history(reader: &mut Reader, bodies: &[crate::particles::Body]) -> Result<History, String> {
    let count = reader.u64()?;
    if count > HISTORY as u64 {
        return Err(format!("state part `{COUPLING_HISTORY_PART}` holds {count} differences, at most {HISTORY}"));
    }
    let unknowns = coupling::unknowns(bodies);
    let mut differences = Vec::new();
    for _ in 0..count {
        let length = reader.u64()?;
        if length != unknowns as u64 {
            return Err(format!(
                "state part `{COUPLING_HISTORY_PART}` has vectors of {length} unknowns, run.toml gives {unknowns}"
            ));
        }
        let mut vector = || -> Result<Vec<f64>, String> { (0..unknowns).map(|_| reader.f64()).collect() };
        differences.push((vector()?, vector()?));
    }
    reader.finish()?;
    Ok(History { differences })
}
