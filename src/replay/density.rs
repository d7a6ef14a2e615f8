//! Time-averaged squirmer number density around an obstacle in its body frame (Fig. 13): the
//! squirmer centres of every frame, taken relative to the obstacle (minimum image) and rotated
//! into its body frame, are counted in square cells of the body x-y plane and divided by the
//! frame count, the cell area and the bulk density n_0 = N / (L_x L_y), so the map shows n / n_0
//! (1 for a uniform suspension). Cells whose centre lies inside the body are marked.

use super::StatOutput;
use super::body_frame::{matched_frames, particles_in_body_frame};
use super::plot::{Figure, MapPanel};
use super::table::{Table, number};
use crate::geometry::BodyShape;
use crate::geometry::PeriodicBox;
use crate::simulation::records::{ObstaclesRecord, ParticlesRecord};

/// The density map.
#[derive(Debug, Clone, PartialEq)]
pub struct DensityMap {
    /// Lower-left corner of the map, body frame.
    pub origin: [f64; 2],
    /// Cell size.
    pub cell: f64,
    /// Cells along body x and y.
    pub size: [usize; 2],
    /// n / n_0 per cell, x fastest.
    pub density: Vec<f64>,
    /// Whether each cell centre lies inside the body.
    pub inside: Vec<bool>,
    /// Frames averaged.
    pub frames: usize,
    /// The body's cross section, for drawing.
    pub outline: Vec<[f64; 2]>,
}

/// The map of obstacle number `index` over a square of half-width `half_width` about its centre.
pub fn compute(
    obstacles: &[ObstaclesRecord],
    particles: &[ParticlesRecord],
    index: usize,
    shape: &BodyShape,
    periodic: &PeriodicBox,
    cell: f64,
    half_width: f64,
) -> DensityMap {
    // At most 1000 cells a side, however large the box.
    let cell = cell.max(2.0 * half_width / 1000.0);
    let cells = ((2.0 * half_width / cell).ceil() as usize).clamp(1, 1000);
    let origin = [-0.5 * cell * cells as f64, -0.5 * cell * cells as f64];
    let mut counts = vec![0u64; cells * cells];
    let mut frames = 0usize;
    let mut squirmers = 0usize;
    for (obstacle_frame, particle_frame) in matched_frames(obstacles, particles) {
        let Some(obstacle) = obstacle_frame.obstacles.get(index) else {
            continue;
        };
        frames += 1;
        squirmers = particle_frame.particles.len();
        for centre in particles_in_body_frame(obstacle, particle_frame, periodic) {
            let i = ((centre[0] - origin[0]) / cell).floor();
            let j = ((centre[1] - origin[1]) / cell).floor();
            if i >= 0.0 && j >= 0.0 && (i as usize) < cells && (j as usize) < cells {
                counts[i as usize + cells * j as usize] += 1;
            }
        }
    }
    let bulk = squirmers as f64 / (periodic.length[0] * periodic.length[1]);
    let scale = if frames > 0 && bulk > 0.0 { 1.0 / (frames as f64 * cell * cell * bulk) } else { 0.0 };
    let mut inside = Vec::with_capacity(cells * cells);
    for j in 0..cells {
        for i in 0..cells {
            let centre = [origin[0] + (i as f64 + 0.5) * cell, origin[1] + (j as f64 + 0.5) * cell, 0.0];
            inside.push(shape.signed_distance(centre) < 0.0);
        }
    }
    DensityMap {
        origin,
        cell,
        size: [cells, cells],
        density: counts.iter().map(|c| *c as f64 * scale).collect(),
        inside,
        frames,
        outline: shape.in_plane_outline(96),
    }
}

/// Table `x,y,density,inside` (cell centres) and the map with a colour bar.
pub fn output(map: &DensityMap) -> StatOutput {
    let mut table = Table::new(&["x", "y", "density", "inside"]);
    let [columns, rows] = map.size;
    for j in 0..rows {
        for i in 0..columns {
            let k = i + columns * j;
            table.rows.push(vec![
                number(map.origin[0] + (i as f64 + 0.5) * map.cell),
                number(map.origin[1] + (j as f64 + 0.5) * map.cell),
                number(map.density[k]),
                u8::from(map.inside[k]).to_string(),
            ]);
        }
    }
    let values = map.density.iter().zip(&map.inside).map(|(d, inside)| if *inside { f64::NAN } else { *d }).collect();
    let panel = MapPanel {
        title: "Squirmer density n / n0 around the obstacle (Fig. 13)".into(),
        x_label: "body x / a".into(),
        y_label: "body y / a".into(),
        value_label: "n / n0".into(),
        origin: map.origin,
        cell: map.cell,
        size: map.size,
        values,
        outline: map.outline.clone(),
    };
    StatOutput { table, figure: Figure::Maps(vec![panel]) }
}
