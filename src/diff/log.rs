//! Two run logs, step by step and channel by channel: the records of each channel are paired
//! by step, every number compared (bitwise or within the tolerance), and a summary kept per
//! channel and quantity; steps logged by one run only are listed.
//!
//! The first difference of the whole log is the one at the smallest step; at equal steps the
//! body channels come first (`/particles`, `/obstacles`), then `/diagnostics`, whose numbers
//! are sums over the bodies and the fluid, then the field planes (the report names the most
//! specific place where the runs part); within a channel, bodies by id, then the quantities in
//! record order.

use serde::Serialize;

use crate::log::RunLog;
use crate::log::{DIAGNOSTICS_TOPIC, FIELDS_TOPIC_PREFIX, OBSTACLES_TOPIC, PARTICLES_TOPIC};
use crate::simulation::records::{
    DiagnosticsRecord, FieldPlaneRecord, ObstacleRecord, ObstaclesRecord, ParticleRecord, ParticlesRecord,
};

use super::compare::{Instance, QuantitySummary, Site, Tolerance, max_magnitude};

/// Steps that one run logged on a channel and the other did not.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepSet {
    pub count: u64,
    pub first: u64,
    pub last: u64,
}

impl StepSet {
    fn of(steps: &[u64]) -> Option<StepSet> {
        Some(StepSet { count: steps.len() as u64, first: *steps.first()?, last: *steps.last()? })
    }
}

/// One channel of the two logs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelDiff {
    pub topic: String,
    /// Steps both logs hold on this channel.
    pub common_steps: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub only_in_a: Option<StepSet>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub only_in_b: Option<StepSet>,
    /// One summary per quantity, in record order.
    pub quantities: Vec<QuantitySummary>,
}

impl ChannelDiff {
    pub fn differs(&self) -> bool {
        self.only_in_a.is_some() || self.only_in_b.is_some() || self.quantities.iter().any(QuantitySummary::differs)
    }
}

/// Where the logs first part.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FirstDifference {
    pub channel: String,
    pub quantity: String,
    #[serde(flatten)]
    pub instance: Instance,
}

/// The comparison of two logs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogDiff {
    /// `/particles`, `/obstacles`, `/diagnostics`, then `/fields/<name>` by name.
    pub channels: Vec<ChannelDiff>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first: Option<FirstDifference>,
}

impl LogDiff {
    pub fn differs(&self) -> bool {
        self.channels.iter().any(ChannelDiff::differs)
    }
}

/// Compare two logs.
/// `box_volume`, when the configurations give it (the same in both), sets the scale of the
/// box-mean velocity (see [`diagnostics`]).
pub fn compare_logs(a: &RunLog, b: &RunLog, tolerance: Tolerance, box_volume: Option<f64>) -> LogDiff {
    let mut channels = vec![
        channel(
            PARTICLES_TOPIC,
            &a.particles,
            &b.particles,
            |r| r.step,
            &PARTICLE_QUANTITIES,
            |q, x, y| particles(q, tolerance, x, y),
        ),
        channel(
            OBSTACLES_TOPIC,
            &a.obstacles,
            &b.obstacles,
            |r| r.step,
            &OBSTACLE_QUANTITIES,
            |q, x, y| obstacles(q, tolerance, x, y),
        ),
        channel(
            DIAGNOSTICS_TOPIC,
            &a.diagnostics,
            &b.diagnostics,
            |r| r.step,
            &DIAGNOSTIC_QUANTITIES,
            |q, x, y| diagnostics(q, tolerance, x, y, box_volume),
        ),
    ];
    let empty = Vec::new();
    let names: std::collections::BTreeSet<&String> = a.fields.keys().chain(b.fields.keys()).collect();
    for name in names {
        let topic = format!("{FIELDS_TOPIC_PREFIX}{name}");
        let in_a = a.fields.get(name).unwrap_or(&empty);
        let in_b = b.fields.get(name).unwrap_or(&empty);
        channels.push(channel(
            &topic,
            in_a,
            in_b,
            |r| r.step,
            &FIELD_QUANTITIES,
            |q, x, y| field_plane(q, tolerance, x, y),
        ));
    }
    // A channel neither log has (`/obstacles` of a run without obstacles) is no finding.
    channels.retain(|channel| channel.common_steps > 0 || channel.differs());
    // Record order: by step, then channel, then body, then quantity (a field plane's samples
    // are already in order within each quantity).
    let first = channels
        .iter()
        .enumerate()
        .flat_map(|(channel_index, channel)| {
            channel.quantities.iter().enumerate().filter_map(move |(quantity_index, quantity)| {
                let instance = quantity.first.as_ref()?;
                let order = (instance.step, channel_index, instance.site.body.unwrap_or(0), quantity_index);
                Some((order, channel, quantity, instance))
            })
        })
        .min_by_key(|(order, ..)| *order)
        .map(|(_, channel, quantity, instance)| FirstDifference {
            channel: channel.topic.clone(),
            quantity: quantity.quantity.clone(),
            instance: instance.clone(),
        });
    LogDiff { channels, first }
}

/// Pair the records of one channel by step (both lists are sorted by step, one per step) and
/// compare each pair with `compare`, which fills the quantities named in `quantities`.
fn channel<T>(
    topic: &str,
    a: &[T],
    b: &[T],
    step: impl Fn(&T) -> u64,
    quantities: &[&str],
    mut compare: impl FnMut(&mut [QuantitySummary], &T, &T),
) -> ChannelDiff {
    let mut summaries: Vec<QuantitySummary> = quantities.iter().map(|q| QuantitySummary::new(topic, q)).collect();
    let (mut only_a, mut only_b) = (Vec::new(), Vec::new());
    let (mut i, mut j, mut common) = (0, 0, 0);
    while i < a.len() || j < b.len() {
        match (a.get(i).map(&step), b.get(j).map(&step)) {
            (Some(x), Some(y)) if x == y => {
                compare(&mut summaries, &a[i], &b[j]);
                common += 1;
                i += 1;
                j += 1;
            }
            (Some(x), Some(y)) if x < y => {
                only_a.push(x);
                i += 1;
            }
            (Some(x), None) => {
                only_a.push(x);
                i += 1;
            }
            (_, Some(y)) => {
                only_b.push(y);
                j += 1;
            }
            (None, None) => unreachable!("the loop runs while either list has records"),
        }
    }
    ChannelDiff {
        topic: topic.to_string(),
        common_steps: common,
        only_in_a: StepSet::of(&only_a),
        only_in_b: StepSet::of(&only_b),
        quantities: summaries,
    }
}

const DIAGNOSTIC_QUANTITIES: [&str; 6] =
    ["time", "kinetic_energy", "max_divergence", "cfl", "contacts", "mean_velocity"];

/// The box-mean velocity is zero up to round-off whenever momentum is conserved, so its own
/// magnitude is no scale: it is compared on the flow's rms velocity sqrt(2 E / V), which bounds
/// it (Cauchy-Schwarz), when the box volume V is known.
fn diagnostics(
    q: &mut [QuantitySummary],
    tolerance: Tolerance,
    a: &DiagnosticsRecord,
    b: &DiagnosticsRecord,
    box_volume: Option<f64>,
) {
    let step = a.step;
    let scalars = [(a.time, b.time), (a.kinetic_energy, b.kinetic_energy), (a.max_divergence, b.max_divergence)];
    for (index, (x, y)) in scalars.into_iter().enumerate() {
        q[index].number(tolerance, step, x, y, 0.0, Site::default);
    }
    q[3].number(tolerance, step, a.cfl, b.cfl, 0.0, Site::default);
    // A contact count is exact whatever the tolerance.
    q[4].number(Tolerance::BITWISE, step, a.contacts as f64, b.contacts as f64, 0.0, Site::default);
    let rms_speed = box_volume
        .map(|volume| (2.0 * a.kinetic_energy.max(b.kinetic_energy).max(0.0) / volume).sqrt())
        .filter(|speed| speed.is_finite())
        .unwrap_or(0.0);
    q[5].vector_on_scale(tolerance, step, &a.mean_velocity, &b.mean_velocity, rms_speed, Site::default);
}

const PARTICLE_QUANTITIES: [&str; 10] = [
    "time",
    "bodies",
    "position",
    "orientation",
    "velocity",
    "angular_velocity",
    "force_hydro",
    "torque_hydro",
    "force_collision",
    "torque_collision",
];

/// Compare the body lists' ids; false (and a `bodies` difference) when they do not pair up.
fn same_bodies(summary: &mut QuantitySummary, step: u64, a: &[u32], b: &[u32]) -> bool {
    if a == b {
        summary.compared += 1;
        return true;
    }
    let describe = |ids: &[u32]| match (ids.first(), ids.last()) {
        (Some(first), Some(last)) => format!("{} bodies, ids {first}..{last}", ids.len()),
        _ => "no bodies".to_string(),
    };
    summary.text(step, Site::default(), &describe(a), &describe(b));
    false
}

fn particles(q: &mut [QuantitySummary], tolerance: Tolerance, a: &ParticlesRecord, b: &ParticlesRecord) {
    let step = a.step;
    q[0].number(tolerance, step, a.time, b.time, 0.0, Site::default);
    let ids = |record: &ParticlesRecord| record.particles.iter().map(|p| p.id).collect::<Vec<_>>();
    if !same_bodies(&mut q[1], step, &ids(a), &ids(b)) {
        return;
    }
    for (x, y) in a.particles.iter().zip(&b.particles) {
        let vectors = |p: &ParticleRecord| {
            [
                p.position,
                p.orientation,
                p.velocity,
                p.angular_velocity,
                p.force_hydro,
                p.torque_hydro,
                p.force_collision,
                p.torque_collision,
            ]
        };
        let site = || Site::body(u64::from(x.id));
        for (index, (u, v)) in vectors(x).iter().zip(vectors(y).iter()).enumerate() {
            q[2 + index].vector(tolerance, step, u, v, site);
        }
    }
}

const OBSTACLE_QUANTITIES: [&str; 11] = [
    "time",
    "bodies",
    "shape",
    "position",
    "quaternion",
    "velocity",
    "angular_velocity",
    "force_hydro",
    "torque_hydro",
    "force_collision",
    "torque_collision",
];

fn obstacles(q: &mut [QuantitySummary], tolerance: Tolerance, a: &ObstaclesRecord, b: &ObstaclesRecord) {
    let step = a.step;
    q[0].number(tolerance, step, a.time, b.time, 0.0, Site::default);
    let ids = |record: &ObstaclesRecord| record.obstacles.iter().map(|o| o.id).collect::<Vec<_>>();
    if !same_bodies(&mut q[1], step, &ids(a), &ids(b)) {
        return;
    }
    for (x, y) in a.obstacles.iter().zip(&b.obstacles) {
        let site = || Site::body(u64::from(x.id));
        q[2].text(step, site(), &x.shape, &y.shape);
        q[3].vector(tolerance, step, &x.position, &y.position, site);
        q[4].vector(tolerance, step, &x.quaternion, &y.quaternion, site);
        let vectors = |o: &ObstacleRecord| {
            [o.velocity, o.angular_velocity, o.force_hydro, o.torque_hydro, o.force_collision, o.torque_collision]
        };
        for (index, (u, v)) in vectors(x).iter().zip(vectors(y).iter()).enumerate() {
            q[5 + index].vector(tolerance, step, u, v, site);
        }
    }
}

const FIELD_QUANTITIES: [&str; 7] = ["time", "plane", "u", "v", "w", "p", "solid"];

fn field_plane(q: &mut [QuantitySummary], tolerance: Tolerance, a: &FieldPlaneRecord, b: &FieldPlaneRecord) {
    let step = a.step;
    q[0].number(tolerance, step, a.time, b.time, 0.0, Site::default);
    let layout = |r: &FieldPlaneRecord| {
        format!(
            "normal {} at {:?}, {}x{} samples from {:?} spaced {:?}",
            r.normal, r.coordinate, r.size[0], r.size[1], r.origin, r.spacing
        )
    };
    let (layout_a, layout_b) = (layout(a), layout(b));
    q[1].text(step, Site::default(), &layout_a, &layout_b);
    if layout_a != layout_b {
        return;
    }
    let rows = u64::from(a.size[0].max(1));
    let bitwise_equal =
        |x: &[f64], y: &[f64]| x.len() == y.len() && x.iter().zip(y).all(|(u, v)| u.to_bits() == v.to_bits());
    let arrays = [(&a.u, &b.u), (&a.v, &b.v), (&a.w, &b.w), (&a.p, &b.p), (&a.solid, &b.solid)];
    let mut compared = Vec::with_capacity(arrays.len());
    for (x, y) in arrays {
        // Bitwise equal arrays need no sample-by-sample comparison.
        compared.push(if bitwise_equal(x, y) { None } else { Some((x.as_slice(), y.as_slice())) });
    }
    // The velocity components share one scale, the plane's largest speed component: a component
    // that vanishes by symmetry on the plane (w on the monolayer's own plane) is round-off, and
    // its own magnitude is no scale for it.
    let velocity_scale = if compared[..3].iter().all(Option::is_none) {
        0.0
    } else {
        let mut scale = 0.0_f64;
        for (x, y) in &arrays[..3] {
            scale = scale.max(max_magnitude(x.iter().copied(), y.iter().copied()));
        }
        scale
    };
    for (index, pair) in compared.into_iter().enumerate() {
        let summary = &mut q[2 + index];
        let Some((x, y)) = pair else {
            summary.compared += u64::from(a.size[0]) * u64::from(a.size[1]);
            continue;
        };
        if x.len() != y.len() {
            summary.text(step, Site::default(), &format!("{} samples", x.len()), &format!("{} samples", y.len()));
            continue;
        }
        let own = max_magnitude(x.iter().copied(), y.iter().copied());
        let scale = if index < 3 { own.max(velocity_scale) } else { own };
        for (sample, (u, v)) in x.iter().zip(y).enumerate() {
            let sample = sample as u64;
            summary.number(tolerance, step, *u, *v, scale, || Site {
                sample: Some([sample % rows, sample / rows]),
                ..Site::default()
            });
        }
    }
}
