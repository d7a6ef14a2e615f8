//! Trajectories of squirmers and obstacles, unwrapped across periodic boundaries: the pair paths
//! of Fig. 2(a-c) and the obstacle's centre-of-mass path of Fig. 11(a).
//!
//! Every body is kept. The table and the drawing hold at most [`ROW_BUDGET`] rows: a longer
//! log is thinned to every k-th frame (plus the last), the same frames for every body, so a
//! suspension of 400 over 10^4 frames stays a table of tens of megabytes. The plot is drawn in
//! the plane of motion: x-y in a monolayer, otherwise the two axes along which the paths extend
//! most (y-z for the side-by-side pair of Fig. 2, which swims along z and parts along y).
//! Obstacles are drawn as their cross section at the first and the last frame (when the plane
//! is x-y); squirmers by id on a colour bar, or by name in a legend when there are few.

use super::StatOutput;
use super::plot::Figure;
use super::scene::{ColourBar, Item, MarkerKind, Paint, Painted, ScenePanel};
use super::table::{Table, number};
use crate::geometry::{BodyShape, PeriodicBox, Quaternion, rotate};
use crate::simulation::records::{ObstaclesRecord, ParticlesRecord};

/// Most rows of the table (bodies times kept frames).
pub const ROW_BUDGET: usize = 1_000_000;

/// Squirmers up to this count are named in a legend; more get a colour bar of their ids.
pub const LEGEND_LIMIT: usize = 8;

/// One body's unwrapped path.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// "squirmer" or "obstacle".
    pub body: &'static str,
    /// The body's id in the log.
    pub id: u32,
    /// Times of the kept frames.
    pub times: Vec<f64>,
    /// Unwrapped positions at those times.
    pub positions: Vec<[f64; 3]>,
    /// An obstacle's cross section (from run.toml) and its pose at the first and last frame.
    pub poses: Option<ObstaclePoses>,
}

/// An obstacle's shape and its orientation at the start and end of its track.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstaclePoses {
    /// Its shape.
    pub shape: BodyShape,
    /// Body-to-lab rotation at the first frame.
    pub start: Quaternion,
    /// At the last frame.
    pub end: Quaternion,
}

/// Every body's track and the plane the paths are drawn in.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectories {
    /// Obstacles first, then squirmers, in log order.
    pub tracks: Vec<Track>,
    /// The two axes of the plane of motion, in increasing order.
    pub axes: [usize; 2],
    /// The box, drawn as a rectangle in that plane.
    pub box_length: [f64; 3],
}

/// Indices of the frames kept for `bodies` bodies: every `stride`-th and the last.
pub fn kept_frames(frames: usize, bodies: usize) -> Vec<usize> {
    let stride = (frames * bodies).div_ceil(ROW_BUDGET).max(1);
    let mut kept: Vec<usize> = (0..frames).step_by(stride).collect();
    if frames > 0 && kept.last() != Some(&(frames - 1)) {
        kept.push(frames - 1);
    }
    kept
}

/// The two axes along which the tracks extend most (their summed ranges), in increasing order;
/// x-y when `planar`.
pub fn plane_of_motion(tracks: &[Track], planar: bool) -> [usize; 2] {
    if planar {
        return [0, 1];
    }
    let mut extent = [0.0f64; 3];
    for track in tracks {
        for (axis, total) in extent.iter_mut().enumerate() {
            let values = track.positions.iter().map(|p| p[axis]);
            let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
            if high >= low {
                *total += high - low;
            }
        }
    }
    // The axis of least extent is left out; ties keep the lower axes.
    let dropped = (0..3).rev().min_by(|a, b| extent[*a].total_cmp(&extent[*b])).unwrap_or(2);
    let mut axes = [0, 1];
    let mut next = 0;
    for axis in 0..3 {
        if axis != dropped {
            axes[next] = axis;
            next += 1;
        }
    }
    axes
}

/// Unwrapped tracks of every obstacle and squirmer; `shapes[id]` is obstacle id's shape from
/// run.toml (`None` draws no outline). Frames must list the same bodies in the same order (the
/// replay checks this first).
pub fn compute(
    particles: &[ParticlesRecord],
    obstacles: &[ObstaclesRecord],
    shapes: &[Option<BodyShape>],
    periodic: &PeriodicBox,
    planar: bool,
) -> Trajectories {
    let obstacle_bodies = obstacles.first().map_or(0, |f| f.obstacles.len());
    let squirmer_bodies = particles.first().map_or(0, |f| f.particles.len());
    let bodies = obstacle_bodies + squirmer_bodies;
    let mut tracks = Vec::new();
    for index in 0..obstacle_bodies {
        let first = &obstacles[0].obstacles[index];
        let (times, wrapped): (Vec<f64>, Vec<[f64; 3]>) =
            obstacles.iter().filter_map(|frame| Some((frame.time, frame.obstacles.get(index)?.position))).unzip();
        let last = obstacles.last().and_then(|frame| frame.obstacles.get(index)).unwrap_or(first);
        let poses = shapes.get(first.id as usize).copied().flatten().map(|shape| ObstaclePoses {
            shape,
            start: first.quaternion,
            end: last.quaternion,
        });
        let track = Track { body: "obstacle", id: first.id, times, positions: periodic.unwrap(&wrapped), poses };
        tracks.push(thinned(track, bodies));
    }
    for index in 0..squirmer_bodies {
        let first = &particles[0].particles[index];
        let (times, wrapped): (Vec<f64>, Vec<[f64; 3]>) =
            particles.iter().filter_map(|frame| Some((frame.time, frame.particles.get(index)?.position))).unzip();
        let track = Track { body: "squirmer", id: first.id, times, positions: periodic.unwrap(&wrapped), poses: None };
        tracks.push(thinned(track, bodies));
    }
    let axes = plane_of_motion(&tracks, planar);
    Trajectories { tracks, axes, box_length: periodic.length }
}

/// The track at the kept frames only (unwrapped before thinning, so crossings are not lost).
fn thinned(track: Track, bodies: usize) -> Track {
    let kept = kept_frames(track.times.len(), bodies);
    Track {
        times: kept.iter().map(|&k| track.times[k]).collect(),
        positions: kept.iter().map(|&k| track.positions[k]).collect(),
        ..track
    }
}

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// The outline of `poses.shape` turned by `quaternion` and moved to `centre`, in x-y.
fn placed_outline(shape: &BodyShape, quaternion: Quaternion, centre: [f64; 3]) -> Vec<[f64; 2]> {
    shape
        .in_plane_outline(96)
        .iter()
        .map(|v| {
            let lab = rotate(quaternion, [v[0], v[1], 0.0]);
            [centre[0] + lab[0], centre[1] + lab[1]]
        })
        .collect()
}

/// Table `body,id,time,x,y,z` and the paths drawn to scale in the plane of motion.
pub fn output(trajectories: &Trajectories) -> StatOutput {
    let [a, b] = trajectories.axes;
    let mut table = Table::new(&["body", "id", "time", "x", "y", "z"]);
    let squirmers: Vec<&Track> = trajectories.tracks.iter().filter(|t| t.body == "squirmer").collect();
    let few = squirmers.len() <= LEGEND_LIMIT;
    let (low_id, high_id) =
        squirmers.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), t| (l.min(t.id as f64), h.max(t.id as f64)));
    let mut items = Vec::new();
    let mut legend = Vec::new();
    let length = trajectories.box_length;
    let corners = [[0.0, 0.0], [length[a], 0.0], [length[a], length[b]], [0.0, length[b]]];
    items.push(Painted { item: Item::Outline { vertices: corners.to_vec(), dashed: false }, paint: Paint::Black });
    let (mut x_range, mut y_range) = ([0.0, length[a]], [0.0, length[b]]);
    let mut squirmer_index = 0;
    for track in &trajectories.tracks {
        for (time, position) in track.times.iter().zip(&track.positions) {
            table.rows.push(vec![
                track.body.to_string(),
                track.id.to_string(),
                number(*time),
                number(position[0]),
                number(position[1]),
                number(position[2]),
            ]);
        }
        let path: Vec<[f64; 2]> = track.positions.iter().map(|p| [p[a], p[b]]).collect();
        for point in &path {
            x_range = [x_range[0].min(point[0]), x_range[1].max(point[0])];
            y_range = [y_range[0].min(point[1]), y_range[1].max(point[1])];
        }
        let paint = if track.body == "obstacle" {
            Paint::Black
        } else if few {
            squirmer_index += 1;
            Paint::Palette(squirmer_index - 1)
        } else {
            Paint::Scale(track.id as f64)
        };
        if track.body == "obstacle" || few {
            legend.push((format!("{} {}", track.body, track.id), paint));
        }
        if let (Some(poses), [0, 1]) = (&track.poses, trajectories.axes) {
            for (quaternion, position, dashed) in
                [(poses.start, track.positions.first(), true), (poses.end, track.positions.last(), false)]
            {
                if let Some(centre) = position {
                    let vertices = placed_outline(&poses.shape, quaternion, *centre);
                    items.push(Painted { item: Item::Outline { vertices, dashed }, paint });
                }
            }
        }
        if let (Some(start), Some(end)) = (path.first().copied(), path.last().copied()) {
            items.push(Painted { item: Item::Path(path), paint });
            items.push(Painted { item: Item::Marker { point: start, kind: MarkerKind::Start }, paint });
            items.push(Painted { item: Item::Marker { point: end, kind: MarkerKind::End }, paint });
        }
    }
    if trajectories.tracks.iter().any(|t| t.poses.is_some()) && trajectories.axes == [0, 1] {
        legend.push(("obstacle: dashed start, solid end".into(), Paint::Black));
    }
    legend.push(("circle: start, square: end".into(), Paint::Black));
    legend.push(("box".into(), Paint::Black));
    let pad = |range: [f64; 2]| {
        let margin = 0.03 * (range[1] - range[0]).max(1e-9);
        [range[0] - margin, range[1] + margin]
    };
    let panel = ScenePanel {
        title: "Trajectories, unwrapped (Fig. 2, Fig. 11a)".into(),
        x_label: format!("{} / a", AXIS_NAMES[a]),
        y_label: format!("{} / a", AXIS_NAMES[b]),
        x_range: pad(x_range),
        y_range: pad(y_range),
        background: None,
        arrows: Default::default(),
        items,
        colour_bar: (!few).then(|| ColourBar { label: "squirmer id".into(), low: low_id, high: high_id }),
        legend,
    };
    StatOutput { table, figure: Figure::Scenes(vec![panel]) }
}
