//! The monolayer's in-plane flow with every squirmer drawn (Fig. 4a-c, e-g): the velocity (u, v)
//! of the last logged monolayer plane in the time window as arrows, and each squirmer at that
//! step as a disc of radius a coloured by its bond order |q6|^2 (the `q6` module's definition).

use super::StatOutput;
use super::fields::{PlaneView, arrow_stride, view};
use super::plot::Figure;
use super::q6::frame_bond_order;
use super::scene::{Arrows, ColourBar, Item, Paint, Painted, ScenePanel};
use super::table::{Table, number};
use super::{ReplayError, nearest_frame};
use crate::geometry::PeriodicBox;
use crate::simulation::records::{FieldPlaneRecord, ParticlesRecord};

/// Arrows along the longer side of the plane.
const ARROWS_ACROSS: usize = 40;

/// One squirmer of the snapshot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Squirmer {
    /// Its id.
    pub id: u32,
    /// In-plane centre (wrapped into the box).
    pub centre: [f64; 2],
    /// |q6|^2 at this step.
    pub bond_order: f64,
}

/// The snapshot: arrows of (u, v) and the squirmers.
#[derive(Debug, Clone, PartialEq)]
pub struct MonolayerFlow {
    /// Step and time of the plane record.
    pub step: u64,
    /// Time of the plane record.
    pub time: f64,
    /// Sampled arrow tails (x, y).
    pub tails: Vec<[f64; 2]>,
    /// (u, v) at the tails.
    pub vectors: Vec<[f64; 2]>,
    /// The squirmers of the /particles frame nearest in time.
    pub squirmers: Vec<Squirmer>,
    /// Squirmer radius.
    pub radius: f64,
    /// Box side along x and y.
    pub extent: [f64; 2],
}

/// The snapshot at the last plane record of `planes` (in the window) and the particles frame
/// nearest to it in time.
pub fn compute(
    planes: &[FieldPlaneRecord],
    particles: &[ParticlesRecord],
    periodic: &PeriodicBox,
    radius: f64,
) -> Result<MonolayerFlow, ReplayError> {
    let record = planes.last().ok_or_else(|| ReplayError::BadData { what: "no monolayer plane record".into() })?;
    let plane: PlaneView = view(record)?;
    let stride = arrow_stride(plane.size, ARROWS_ACROSS);
    let (tails, vectors) = plane.arrows(stride);
    let frame = nearest_frame(particles, record.time)
        .ok_or_else(|| ReplayError::BadData { what: "no /particles frame for the monolayer flow".into() })?;
    let positions: Vec<[f64; 3]> = frame.particles.iter().map(|p| p.position).collect();
    let bond_order = frame_bond_order(&positions, periodic);
    let squirmers = frame
        .particles
        .iter()
        .enumerate()
        .map(|(k, p)| Squirmer {
            id: p.id,
            centre: [p.position[0], p.position[1]],
            bond_order: bond_order.get(k).copied().unwrap_or(f64::NAN),
        })
        .collect();
    Ok(MonolayerFlow {
        step: record.step,
        time: record.time,
        tails,
        vectors,
        squirmers,
        radius,
        extent: [periodic.length[0], periodic.length[1]],
    })
}

/// Table `kind,id,x,y,u,v,q6_squared` (kind "flow" for an arrow, "squirmer" for a body; empty
/// cells where a column does not apply) and the scene.
pub fn output(flow: &MonolayerFlow) -> StatOutput {
    let mut table = Table::new(&["kind", "id", "x", "y", "u", "v", "q6_squared"]);
    for (tail, vector) in flow.tails.iter().zip(&flow.vectors) {
        let cells = [number(tail[0]), number(tail[1]), number(vector[0]), number(vector[1])];
        table.rows.push([vec!["flow".to_string(), String::new()], cells.to_vec(), vec![String::new()]].concat());
    }
    let mut items = Vec::new();
    for squirmer in &flow.squirmers {
        table.rows.push(vec![
            "squirmer".into(),
            squirmer.id.to_string(),
            number(squirmer.centre[0]),
            number(squirmer.centre[1]),
            String::new(),
            String::new(),
            number(squirmer.bond_order),
        ]);
        items.push(Painted {
            item: Item::Disc { centre: squirmer.centre, radius: flow.radius },
            paint: Paint::Scale(squirmer.bond_order),
        });
    }
    let spacing = flow.tails.get(1).map_or(1.0, |second| (second[0] - flow.tails[0][0]).abs());
    let panel = ScenePanel {
        title: format!("Monolayer flow (u, v) at t = {} (Fig. 4a-c, e-g)", number(flow.time)),
        x_label: "x / a".into(),
        y_label: "y / a".into(),
        x_range: [0.0, flow.extent[0]],
        y_range: [0.0, flow.extent[1]],
        background: None,
        arrows: Arrows {
            tails: flow.tails.clone(),
            vectors: flow.vectors.clone(),
            spacing,
            label: "(u, v) in the plane".into(),
        },
        items,
        colour_bar: Some(ColourBar { label: "|q6|^2 of each squirmer".into(), low: 0.0, high: 1.0 }),
        legend: Vec::new(),
    };
    StatOutput { table, figure: Figure::Scenes(vec![panel]) }
}
