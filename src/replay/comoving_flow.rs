//! The flow around a swimmer in its co-moving frame (Fig. 1b-d): on a logged plane through the
//! swimming axis of the first squirmer, the velocity less the swimmer's own velocity U, as
//! arrows of its in-plane part over a map of its component along the plane's first axis (u for
//! a plane normal to y, as in the paper), within a few radii of the swimmer. The plane is the
//! latest record in the time window for which the squirmer's centre lies within one sample
//! spacing of the plane and its direction e lies in it (|e . n| < 0.05), with the /particles
//! frame of the same step.

use super::StatOutput;
use super::fields::{arrow_stride, view};
use super::plot::Figure;
use super::scene::{Arrows, Background, ColourBar, Item, Paint, Painted, ScenePanel};
use super::table::{Table, number};
use crate::geometry::PeriodicBox;
use crate::simulation::records::{FieldPlaneRecord, ParticleRecord, ParticlesRecord};

/// Half width of the drawn square around the swimmer, in radii.
pub const HALF_WIDTH_RADII: f64 = 5.0;

/// Arrows across the drawn square.
const ARROWS_ACROSS: usize = 24;

/// Largest |e . n| for the swimming direction to count as lying in the plane.
const IN_PLANE_TOLERANCE: f64 = 0.05;

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// The latest plane record (over every plane) through the first squirmer's axis, with that
/// squirmer at the same step.
pub fn find<'a>(
    planes: &[(&'a str, &'a [FieldPlaneRecord])],
    particles: &'a [ParticlesRecord],
) -> Option<(&'a FieldPlaneRecord, &'a ParticleRecord)> {
    let mut best: Option<(&FieldPlaneRecord, &ParticleRecord)> = None;
    for (_, records) in planes {
        for record in records.iter().rev() {
            if best.is_some_and(|(chosen, _)| chosen.time >= record.time) {
                break;
            }
            let Ok(index) = particles.binary_search_by_key(&record.step, |frame| frame.step) else {
                continue;
            };
            let Some(swimmer) = particles[index].particles.first() else {
                continue;
            };
            let normal = record.normal.index();
            let through_centre = (swimmer.position[normal] - record.coordinate).abs() <= record.spacing;
            if through_centre && swimmer.orientation[normal].abs() < IN_PLANE_TOLERANCE {
                best = Some((record, swimmer));
                break;
            }
        }
    }
    best
}

/// The co-moving velocity around the swimmer on its grid of samples.
#[derive(Debug, Clone, PartialEq)]
pub struct ComovingFlow {
    /// Plane name, for the caption.
    pub plane: String,
    /// The plane's in-plane axes.
    pub axes: [usize; 2],
    /// Time of the record.
    pub time: f64,
    /// Squirmer id.
    pub id: u32,
    /// Swimming direction projected on the plane.
    pub direction: [f64; 2],
    /// Squirmer radius.
    pub radius: f64,
    /// Sample spacing.
    pub spacing: f64,
    /// Samples along each side of the square around the swimmer.
    pub side: usize,
    /// Offsets from the centre of each sample of the square (first axis fastest).
    pub offsets: Vec<[f64; 2]>,
    /// u - U in the plane at each sample (`NaN` where no sample falls).
    pub relative: Vec<[f64; 2]>,
    /// Solid mask at each sample (`NaN` where no sample falls).
    pub solid: Vec<f64>,
}

/// The co-moving flow of `swimmer` on `record`; offsets are minimum images, so the square may
/// cross a periodic side of the plane.
pub fn compute(
    record: &FieldPlaneRecord,
    swimmer: &ParticleRecord,
    periodic: &PeriodicBox,
    radius: f64,
) -> Result<ComovingFlow, super::ReplayError> {
    let plane = view(record)?;
    let [a, b] = plane.axes;
    let half = (HALF_WIDTH_RADII * radius).min(0.5 * plane.spacing * plane.size[0].min(plane.size[1]) as f64);
    let side = (2.0 * half / plane.spacing).round().max(1.0) as usize;
    let cells = side * side;
    let mut flow = ComovingFlow {
        plane: record.name.clone(),
        axes: plane.axes,
        time: record.time,
        id: swimmer.id,
        direction: [swimmer.orientation[a], swimmer.orientation[b]],
        radius,
        spacing: plane.spacing,
        side,
        offsets: (0..cells)
            .map(|k| {
                let (i, j) = (k % side, k / side);
                [-half + plane.spacing * (i as f64 + 0.5), -half + plane.spacing * (j as f64 + 0.5)]
            })
            .collect(),
        relative: vec![[f64::NAN; 2]; cells],
        solid: vec![f64::NAN; cells],
    };
    for index in 0..plane.size[0] * plane.size[1] {
        let at = plane.position(index);
        let mut sample = [0.0; 3];
        sample[a] = at[0];
        sample[b] = at[1];
        sample[plane.normal] = plane.coordinate;
        let offset = periodic.separation(swimmer.position, sample);
        let (i, j) = ((offset[a] + half) / plane.spacing, (offset[b] + half) / plane.spacing);
        if !(i >= 0.0 && j >= 0.0 && i < side as f64 && j < side as f64) {
            continue;
        }
        let cell = i.floor() as usize + side * j.floor() as usize;
        let velocity = plane.velocity_at(index);
        flow.offsets[cell] = [offset[a], offset[b]];
        flow.relative[cell] = [velocity[a] - swimmer.velocity[a], velocity[b] - swimmer.velocity[b]];
        flow.solid[cell] = plane.solid[index];
    }
    Ok(flow)
}

/// Table `r_<a>,r_<b>,<u_a>_rel,<u_b>_rel,solid` (offsets from the centre) and the scene.
pub fn output(flow: &ComovingFlow) -> StatOutput {
    let [a, b] = flow.axes.map(|axis| AXIS_NAMES[axis]);
    let mut table =
        Table::new(&[&format!("r_{a}"), &format!("r_{b}"), &format!("u_{a}_rel"), &format!("u_{b}_rel"), "solid"]);
    for ((offset, relative), solid) in flow.offsets.iter().zip(&flow.relative).zip(&flow.solid) {
        if solid.is_finite() {
            table.push_numbers(&[offset[0], offset[1], relative[0], relative[1], *solid]);
        }
    }
    let colour: Vec<f64> =
        flow.relative.iter().zip(&flow.solid).map(|(r, s)| if *s < 0.5 { r[0] } else { f64::NAN }).collect();
    let limit = colour.iter().copied().filter(|v| v.is_finite()).fold(0.0, |m: f64, v| m.max(v.abs()));
    let stride = arrow_stride([flow.side, flow.side], ARROWS_ACROSS);
    let (mut tails, mut vectors) = (Vec::new(), Vec::new());
    for j in (stride / 2..flow.side).step_by(stride) {
        for i in (stride / 2..flow.side).step_by(stride) {
            let cell = i + flow.side * j;
            if flow.solid[cell] < 0.5 {
                tails.push(flow.offsets[cell]);
                vectors.push(flow.relative[cell]);
            }
        }
    }
    let half = 0.5 * flow.spacing * flow.side as f64;
    let body: Vec<[f64; 2]> = (0..64)
        .map(|k| {
            let angle = 2.0 * std::f64::consts::PI * k as f64 / 64.0;
            [flow.radius * libm::cos(angle), flow.radius * libm::sin(angle)]
        })
        .collect();
    let heading = [1.5 * flow.radius * flow.direction[0], 1.5 * flow.radius * flow.direction[1]];
    let panel = ScenePanel {
        title: format!(
            "Squirmer {} co-moving flow on {} at t = {} (Fig. 1b-d)",
            flow.id,
            flow.plane,
            number(flow.time)
        ),
        x_label: format!("{a} - X_{a} (radii)"),
        y_label: format!("{b} - X_{b} (radii)"),
        x_range: [-half, half],
        y_range: [-half, half],
        background: Some(Background {
            origin: [-half, -half],
            cell: flow.spacing,
            size: [flow.side, flow.side],
            values: colour,
        }),
        arrows: Arrows {
            tails,
            vectors,
            spacing: flow.spacing * stride as f64,
            label: format!("u - U in the {a}-{b} plane"),
        },
        items: vec![
            Painted { item: Item::Outline { vertices: body, dashed: false }, paint: Paint::Black },
            Painted { item: Item::Path(vec![[0.0, 0.0], heading]), paint: Paint::Black },
        ],
        colour_bar: Some(ColourBar { label: format!("u_{a} - U_{a} (U0; grey: solid)"), low: -limit, high: limit }),
        legend: vec![("swimmer outline and direction e".into(), Paint::Black)],
    };
    StatOutput { table, figure: Figure::Scenes(vec![panel]) }
}
