//! Canonical byte form of the [`State`]: named parts in a fixed order, every number as its raw
//! little-endian bits. The state hash (`checkpoint::state_hash`) and checkpoints are built on it; per-part digests
//! name what differs when two states do not match. What the configuration determines (grid,
//! collocation point offsets and volumes, body kinds) is rebuilt from it, not stored.

use crate::config::Config;
use crate::geometry::Vector;
use crate::grid::{Field, VectorField};

use super::{Simulation, State};

/// Part names, in serialization order.
pub const PART_NAMES: [&str; 5] = ["clock", "velocity", "pressure", "previous_convection", "bodies"];

struct Writer(Vec<u8>);

impl Writer {
    fn u64(&mut self, value: u64) {
        self.0.extend_from_slice(&value.to_le_bytes());
    }
    fn f64(&mut self, value: f64) {
        self.0.extend_from_slice(&value.to_le_bytes());
    }
    fn f64s(&mut self, values: &[f64]) {
        self.0.reserve(values.len() * 8);
        for value in values {
            self.f64(*value);
        }
    }
    fn field(&mut self, field: &Field) {
        for n in field.shape {
            self.u64(n as u64);
        }
        self.f64s(&field.data);
    }
}

/// Reader over one part; every read is bounds-checked.
struct Reader<'a> {
    bytes: &'a [u8],
    part: &'static str,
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

/// The canonical parts of a state, in [`PART_NAMES`] order.
pub fn state_parts(state: &State) -> Vec<(&'static str, Vec<u8>)> {
    let mut clock = Writer(Vec::new());
    clock.u64(state.step);
    clock.f64(state.time);
    clock.u64(state.contacts);
    let mut velocity = Writer(Vec::new());
    for component in &state.fluid.velocity.components {
        velocity.field(component);
    }
    let mut pressure = Writer(Vec::new());
    pressure.field(&state.fluid.pressure);
    let mut previous = Writer(Vec::new());
    match &state.fluid.previous_convection {
        None => previous.u64(0),
        Some(convection) => {
            previous.u64(1);
            for component in &convection.components {
                previous.field(component);
            }
        }
    }
    let mut bodies = Writer(Vec::new());
    bodies.u64(state.bodies.len() as u64);
    for body in &state.bodies {
        let rigid = &body.rigid;
        bodies.f64s(&rigid.position);
        bodies.f64s(&rigid.quaternion);
        bodies.f64s(&rigid.velocity);
        bodies.f64s(&rigid.angular_velocity);
        let loads = &body.loads;
        for vector in [loads.force_hydro, loads.torque_hydro, loads.force_collision, loads.torque_collision] {
            bodies.f64s(&vector);
        }
        bodies.u64(body.lambda.len() as u64);
        for lambda in &body.lambda {
            bodies.f64s(lambda);
        }
    }
    vec![
        ("clock", clock.0),
        ("velocity", velocity.0),
        ("pressure", pressure.0),
        ("previous_convection", previous.0),
        ("bodies", bodies.0),
    ]
}

/// Rebuild a simulation from its configuration and canonical parts (as `state_parts` wrote
/// them). The error says which part does not fit.
pub fn restore(config: &Config, parts: &[(String, Vec<u8>)]) -> Result<Simulation, String> {
    let mut simulation = Simulation::new(config).map_err(|e| e.to_string())?;
    let names: Vec<&str> = parts.iter().map(|(name, _)| name.as_str()).collect();
    if names != PART_NAMES {
        return Err(format!("state parts are {names:?}, expected {PART_NAMES:?}"));
    }
    let part = |index: usize| Reader { bytes: &parts[index].1, part: PART_NAMES[index] };
    let state = &mut simulation.state;
    let mut clock = part(0);
    state.step = clock.u64()?;
    state.time = clock.f64()?;
    state.contacts = clock.u64()?;
    clock.finish()?;
    let mut velocity = part(1);
    for component in &mut state.fluid.velocity.components {
        velocity.field_into(component)?;
    }
    velocity.finish()?;
    let mut pressure = part(2);
    pressure.field_into(&mut state.fluid.pressure)?;
    pressure.finish()?;
    let mut previous = part(3);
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
    let mut bodies = part(4);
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
    Ok(simulation)
}
