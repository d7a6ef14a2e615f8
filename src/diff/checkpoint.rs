//! Two checkpoints part by part (`schemas/checkpoint.md`): the clock, each velocity component,
//! the pressure, each component of the previous convective term, every body's rigid state and
//! loads, every body's lambda, and the log sequence counters. Each is bitwise equal, or its
//! largest difference is given with the grid node, body or collocation point.
//!
//! The parts are read here straight from their documented byte layout rather than restored
//! into a `Simulation`: a restore needs the configuration (two runs being compared may not
//! share one) and allocates the solver's workspace, several times the state, twice.

use serde::Serialize;

use crate::checkpoint::Checkpoint;

use super::DiffError;
use super::compare::{QuantitySummary, Site, Tolerance, max_magnitude, norm};

/// One part of the two checkpoints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartDiff {
    /// `velocity.u`, `pressure`, `previous_convection.w`, `clock.time`, `squirmer 3 state`,
    /// `obstacle 0 lambda` (`body N` when the configuration is unknown), `log_sequences`, ...
    pub part: String,
    pub bitwise_equal: bool,
    /// The comparison of its numbers (absent for parts compared as bytes only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub summary: Option<QuantitySummary>,
}

impl PartDiff {
    /// One of a body's two parts (state, lambda).
    pub fn is_body_part(&self) -> bool {
        ["squirmer ", "obstacle ", "body "].iter().any(|prefix| self.part.starts_with(prefix))
    }

    pub fn differs(&self) -> bool {
        match &self.summary {
            Some(summary) => summary.differs(),
            None => !self.bitwise_equal,
        }
    }
}

/// The comparison of two checkpoints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckpointDiff {
    pub step_a: u64,
    pub step_b: u64,
    pub state_hash_a: String,
    pub state_hash_b: String,
    /// Every part, in file order; bodies by index (squirmers by id, then obstacles).
    pub parts: Vec<PartDiff>,
}

impl CheckpointDiff {
    pub fn differs(&self) -> bool {
        self.parts.iter().any(PartDiff::differs)
    }
}

/// The rigid-body quantities of a body in the `bodies` part, with their lengths.
const BODY_STATE: [(&str, usize); 8] = [
    ("position", 3),
    ("quaternion", 4),
    ("velocity", 3),
    ("angular_velocity", 3),
    ("force_hydro", 3),
    ("torque_hydro", 3),
    ("force_collision", 3),
    ("torque_collision", 3),
];
const BODY_STATE_VALUES: usize = 25;

/// Compare two checkpoints that both verified on reading. `obstacles`, the number of obstacles
/// when the configuration is known, tells squirmers (first, by id) from obstacles among the
/// bodies.
pub fn compare_checkpoints(
    a: &Checkpoint,
    b: &Checkpoint,
    tolerance: Tolerance,
    obstacles: Option<usize>,
) -> Result<CheckpointDiff, DiffError> {
    let step = a.header.step;
    let mut parts = Vec::new();
    let names = |c: &Checkpoint| c.parts.iter().map(|(name, _)| name.clone()).collect::<Vec<_>>();
    if names(a) != names(b) {
        let mut summary = QuantitySummary::new("checkpoint", "parts");
        summary.text(step, Site::default(), &names(a).join(","), &names(b).join(","));
        parts.push(PartDiff { part: "parts".into(), bitwise_equal: false, summary: Some(summary) });
    }
    for ((name, x), (_, y)) in a.parts.iter().zip(&b.parts).filter(|((n, _), (m, _))| n == m) {
        let unreadable = |side: &str, reason: String| DiffError::Unreadable(format!("checkpoint {side}: {reason}"));
        let layout_a = Part::parse(name, x).map_err(|reason| unreadable("A", reason))?;
        let layout_b = Part::parse(name, y).map_err(|reason| unreadable("B", reason))?;
        match (layout_a, layout_b) {
            (Part::Fields(fa), Part::Fields(fb)) if fa.len() == fb.len() => {
                for ((label, u), (_, v)) in fa.iter().zip(&fb) {
                    parts.push(field(&format!("{name}{label}"), step, tolerance, u, v));
                }
            }
            (Part::Clock(ca), Part::Clock(cb)) => {
                for (label, (u, v)) in ["step", "time", "contacts"].iter().zip(ca.iter().zip(&cb)) {
                    let mut summary = QuantitySummary::new("checkpoint", &format!("clock.{label}"));
                    let exact = if *label == "time" { tolerance } else { Tolerance::BITWISE };
                    summary.number(exact, step, *u, *v, 0.0, Site::default);
                    parts.push(numbers(&format!("clock.{label}"), summary));
                }
            }
            (Part::Bodies(ba), Part::Bodies(bb)) if ba.len() == bb.len() => {
                for (index, (u, v)) in ba.iter().zip(&bb).enumerate() {
                    let name = BodyName::of(index, ba.len(), obstacles);
                    parts.extend(body(&name, step, tolerance, u, v));
                }
            }
            (Part::Bodies(ba), Part::Bodies(bb)) => {
                let mut summary = QuantitySummary::new("checkpoint", "bodies");
                summary.text(step, Site::default(), &format!("{} bodies", ba.len()), &format!("{} bodies", bb.len()));
                parts.push(numbers("bodies", summary));
            }
            (Part::History(ha), Part::History(hb)) if ha.len() == hb.len() => {
                for (index, (a, b)) in ha.iter().zip(&hb).enumerate() {
                    for (label, (u, v)) in ["iterates", "steps"].iter().zip(a.iter().zip(b)) {
                        parts.push(field(&format!("{name}.{index}.{label}"), step, tolerance, u, v));
                    }
                }
            }
            (Part::History(ha), Part::History(hb)) => {
                let mut summary = QuantitySummary::new("checkpoint", name);
                let describe = |count: usize| format!("{count} differences");
                summary.text(step, Site::default(), &describe(ha.len()), &describe(hb.len()));
                parts.push(numbers(name, summary));
            }
            (Part::Fields(fa), Part::Fields(fb)) => {
                let mut summary = QuantitySummary::new("checkpoint", name);
                let describe = |count: usize| format!("{count} fields");
                summary.text(step, Site::default(), &describe(fa.len()), &describe(fb.len()));
                parts.push(numbers(name, summary));
            }
            _ => parts.push(PartDiff { part: name.clone(), bitwise_equal: x == y, summary: None }),
        }
    }
    Ok(CheckpointDiff {
        step_a: a.header.step,
        step_b: b.header.step,
        state_hash_a: a.header.state_hash.clone(),
        state_hash_b: b.header.state_hash.clone(),
        parts,
    })
}

fn numbers(part: &str, summary: QuantitySummary) -> PartDiff {
    PartDiff { part: part.to_string(), bitwise_equal: summary.differing == 0, summary: Some(summary) }
}

/// A grid field as stored: its shape and its values' bytes, x fastest.
struct FieldBytes<'a> {
    shape: [u64; 3],
    values: &'a [u8],
}

fn f64s(bytes: &[u8]) -> impl Iterator<Item = f64> + '_ {
    bytes.chunks_exact(8).map(|chunk| f64::from_le_bytes(chunk.try_into().expect("chunks of 8")))
}

fn field(part: &str, step: u64, tolerance: Tolerance, a: &FieldBytes<'_>, b: &FieldBytes<'_>) -> PartDiff {
    let mut summary = QuantitySummary::new("checkpoint", part);
    if a.shape != b.shape {
        let describe = |s: [u64; 3]| format!("shape {}x{}x{}", s[0], s[1], s[2]);
        summary.text(step, Site::default(), &describe(a.shape), &describe(b.shape));
        return numbers(part, summary);
    }
    if a.values == b.values {
        summary.compared = (a.values.len() / 8) as u64;
        return numbers(part, summary);
    }
    let scale = max_magnitude(f64s(a.values), f64s(b.values));
    let [nx, ny, _] = a.shape;
    for (index, (u, v)) in f64s(a.values).zip(f64s(b.values)).enumerate() {
        let index = index as u64;
        summary.number(tolerance, step, u, v, scale, || Site {
            node: Some([index % nx, index / nx % ny, index / (nx * ny)]),
            ..Site::default()
        });
    }
    numbers(part, summary)
}

/// One body of the `bodies` part.
struct BodyBytes<'a> {
    state: [f64; BODY_STATE_VALUES],
    lambda: &'a [u8],
}

/// A body by kind and its id within the kind (its `id` in `/particles` or `/obstacles`).
struct BodyName {
    kind: &'static str,
    id: u64,
}

impl BodyName {
    fn of(index: usize, count: usize, obstacles: Option<usize>) -> BodyName {
        match obstacles {
            Some(obstacles) if obstacles <= count && index >= count - obstacles => {
                BodyName { kind: "obstacle", id: (index - (count - obstacles)) as u64 }
            }
            Some(_) => BodyName { kind: "squirmer", id: index as u64 },
            None => BodyName { kind: "body", id: index as u64 },
        }
    }
}

fn body(name: &BodyName, step: u64, tolerance: Tolerance, a: &BodyBytes<'_>, b: &BodyBytes<'_>) -> Vec<PartDiff> {
    let label = format!("{} {} state", name.kind, name.id);
    let mut state = QuantitySummary::new("checkpoint", &label);
    let mut offset = 0;
    for (quantity, length) in BODY_STATE {
        let range = offset..offset + length;
        state.vector(tolerance, step, &a.state[range.clone()], &b.state[range], || Site {
            quantity: Some(quantity),
            ..Site::body(name.id)
        });
        offset += length;
    }
    let label_lambda = format!("{} {} lambda", name.kind, name.id);
    let mut lambda = QuantitySummary::new("checkpoint", &label_lambda);
    if a.lambda.len() != b.lambda.len() {
        let describe = |bytes: &[u8]| format!("{} collocation points", bytes.len() / 24);
        lambda.text(step, Site::body(name.id), &describe(a.lambda), &describe(b.lambda));
    } else if a.lambda == b.lambda {
        lambda.compared = (a.lambda.len() / 8) as u64;
    } else {
        let point_norms = |bytes: &[u8]| {
            bytes.chunks_exact(24).map(|point| norm(&f64s(point).collect::<Vec<_>>())).collect::<Vec<_>>()
        };
        let scale = max_magnitude(point_norms(a.lambda).into_iter(), point_norms(b.lambda).into_iter());
        for (value, (u, v)) in f64s(a.lambda).zip(f64s(b.lambda)).enumerate() {
            lambda.number(tolerance, step, u, v, scale, || Site {
                body: Some(name.id),
                point: Some((value / 3) as u64),
                component: Some((value % 3) as u64),
                ..Site::default()
            });
        }
    }
    vec![numbers(&label, state), numbers(&label_lambda, lambda)]
}

/// A part parsed into its pieces, every length checked against the bytes present.
enum Part<'a> {
    Clock([f64; 3]),
    /// (label suffix, field), e.g. (".u", velocity u).
    Fields(Vec<(&'static str, FieldBytes<'a>)>),
    Bodies(Vec<BodyBytes<'a>>),
    /// The implicit coupling's history: per difference its iterates' and its steps' vector,
    /// each as a field of shape (unknowns, 1, 1).
    History(Vec<[FieldBytes<'a>; 2]>),
    /// Compared as bytes.
    Opaque,
}

struct Bytes<'a> {
    rest: &'a [u8],
    part: &'a str,
}

impl<'a> Bytes<'a> {
    fn take(&mut self, count: u64) -> Result<&'a [u8], String> {
        if (self.rest.len() as u64) < count {
            return Err(format!("state part `{}` is shorter than its content", self.part));
        }
        let (head, tail) = self.rest.split_at(count as usize);
        self.rest = tail;
        Ok(head)
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    fn field(&mut self) -> Result<FieldBytes<'a>, String> {
        let shape = [self.u64()?, self.u64()?, self.u64()?];
        let count = shape.iter().try_fold(8u64, |product, n| product.checked_mul(*n));
        let count = count.ok_or_else(|| format!("state part `{}` has an impossible field shape", self.part))?;
        Ok(FieldBytes { shape, values: self.take(count)? })
    }
    fn finish(&self) -> Result<(), String> {
        if self.rest.is_empty() { Ok(()) } else { Err(format!("state part `{}` has trailing bytes", self.part)) }
    }
}

const COMPONENTS: [&str; 3] = [".u", ".v", ".w"];

impl<'a> Part<'a> {
    fn parse(name: &'a str, bytes: &'a [u8]) -> Result<Part<'a>, String> {
        let mut reader = Bytes { rest: bytes, part: name };
        let part = match name {
            "clock" => {
                let step = reader.u64()?;
                let time = f64::from_le_bytes(reader.take(8)?.try_into().expect("8 bytes"));
                let contacts = reader.u64()?;
                Part::Clock([step as f64, time, contacts as f64])
            }
            "velocity" => Part::Fields(
                COMPONENTS.iter().map(|label| Ok((*label, reader.field()?))).collect::<Result<_, String>>()?,
            ),
            "pressure" => Part::Fields(vec![("", reader.field()?)]),
            "previous_convection" => match reader.u64()? {
                // Before the first step there is no previous term: no fields.
                0 => Part::Fields(Vec::new()),
                1 => Part::Fields(
                    COMPONENTS.iter().map(|label| Ok((*label, reader.field()?))).collect::<Result<_, String>>()?,
                ),
                other => return Err(format!("state part `previous_convection` has flag {other}")),
            },
            "bodies" => {
                let count = reader.u64()?;
                let mut bodies = Vec::new();
                for _ in 0..count {
                    let state_bytes = reader.take(8 * BODY_STATE_VALUES as u64)?;
                    let mut state = [0.0; BODY_STATE_VALUES];
                    for (value, number) in state.iter_mut().zip(f64s(state_bytes)) {
                        *value = number;
                    }
                    let points = reader.u64()?;
                    let length = points
                        .checked_mul(24)
                        .ok_or_else(|| "state part `bodies` has an impossible point count".to_string())?;
                    bodies.push(BodyBytes { state, lambda: reader.take(length)? });
                }
                Part::Bodies(bodies)
            }
            "coupling_history" => {
                let count = reader.u64()?;
                let mut differences = Vec::new();
                for _ in 0..count {
                    let length = reader.u64()?;
                    let bytes = length
                        .checked_mul(8)
                        .ok_or_else(|| "state part `coupling_history` has an impossible length".to_string())?;
                    let mut vector = || -> Result<FieldBytes<'a>, String> {
                        Ok(FieldBytes { shape: [length, 1, 1], values: reader.take(bytes)? })
                    };
                    differences.push([vector()?, vector()?]);
                }
                Part::History(differences)
            }
            _ => return Ok(Part::Opaque),
        };
        reader.finish()?;
        Ok(part)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn u64s(values: &[u64]) -> Vec<u8> {
        values.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    #[test]
    fn forged_lengths_are_errors_not_panics_or_allocations() {
        // A shape whose product overflows, a shape larger than the bytes, a truncated clock,
        // a body count far beyond the bytes, a point count that overflows, trailing bytes, a
        // coupling history of more differences or longer vectors than its bytes hold.
        let cases = [
            ("velocity", u64s(&[u64::MAX, u64::MAX, 2])),
            ("pressure", u64s(&[1 << 20, 1 << 20, 1 << 20])),
            ("clock", u64s(&[1])),
            ("bodies", u64s(&[u64::MAX])),
            ("bodies", [u64s(&[1]), vec![0; 200], u64s(&[u64::MAX])].concat()),
            ("pressure", [u64s(&[1, 1, 1, 7]), vec![0]].concat()),
            ("previous_convection", u64s(&[2])),
            ("coupling_history", u64s(&[u64::MAX, 0])),
            ("coupling_history", u64s(&[1, u64::MAX])),
            ("coupling_history", u64s(&[1, 1 << 40])),
        ];
        for (name, bytes) in cases {
            assert!(Part::parse(name, &bytes).is_err(), "{name}: {bytes:?}");
        }
    }

    #[test]
    fn a_field_difference_names_its_grid_node() {
        let field = |values: &[f64]| [u64s(&[2, 2, 2]), values.iter().flat_map(|v| v.to_le_bytes()).collect()].concat();
        let mut values = [1.0; 8];
        let a = field(&values);
        values[6] = 1.5; // i = 0, j = 1, k = 1
        let b = field(&values);
        let (Part::Fields(x), Part::Fields(y)) =
            (Part::parse("pressure", &a).unwrap(), Part::parse("pressure", &b).unwrap())
        else {
            panic!("pressure parses as fields");
        };
        let part = field_diff(&x, &y);
        let max = part.summary.unwrap().max.unwrap();
        assert_eq!(max.site.node, Some([0, 1, 1]));
        assert_eq!((max.abs, max.rel), (Some(0.5), Some(0.5 / 1.5)));
    }

    fn field_diff(x: &[(&str, FieldBytes<'_>)], y: &[(&str, FieldBytes<'_>)]) -> PartDiff {
        field("pressure", 3, Tolerance::BITWISE, &x[0].1, &y[0].1)
    }
}
