//! The Foxglove visualization channels: `/foxglove/scene` (`foxglove.SceneUpdate`: a sphere
//! sized by the radius and an orientation arrow per squirmer, obstacles as spheres, cylinders
//! and triangle-mesh prisms in their pose) and `/foxglove/grid/<name>` (`foxglove.Grid`: a
//! field plane's samples as float64 cells). Built from the squirm records alone, with only
//! arithmetic, `sqrt` and platform-independent `libm` functions, so these payloads are as
//! reproducible as the records themselves.

use crate::geometry::{Axis, BodyShape, quaternion_product, rotate};
use crate::simulation::records::{FieldPlaneRecord, ObstaclesRecord, ParticlesRecord, encode_f64s};
use serde::Serialize;

/// How to draw an obstacle of `shape` in its body frame (the frame of the `/obstacles` pose:
/// position and quaternion): a sphere, a cylinder along body z, or the wedge as a closed
/// triangle mesh of its prism (two boxes cannot draw the chevron: they overlap at the apex and
/// stick out beyond it).
fn obstacle_parts(shape: &BodyShape) -> Vec<Part> {
    match *shape {
        BodyShape::Sphere { radius } => vec![Part::Sphere { pose: Pose::identity(), diameter: 2.0 * radius }],
        BodyShape::Cylinder { radius, height } => {
            vec![Part::Cylinder { pose: Pose::identity(), size: [2.0 * radius, 2.0 * radius, height] }]
        }
        BodyShape::Wedge { height, .. } => {
            let (points, indices) = prism_mesh(&shape.in_plane_outline(0), height);
            vec![Part::Triangles { pose: Pose::identity(), points, indices }]
        }
    }
}

/// The closed, outward-wound triangle mesh of a prism: points `0..n` are the outline at
/// z = -height/2, `n..2n` at +height/2; two fanned caps and two triangles per side face. The
/// outline (body x-y, counter-clockwise, first vertex not repeated) must be star-shaped from its
/// first vertex, which the caps are fanned from: true of any convex outline, and of the wedge's
/// chevron from its apex (the apex lies in both convex arms).
fn prism_mesh(outline: &[[f64; 2]], height: f64) -> (Vec<[f64; 3]>, Vec<u32>) {
    let count = outline.len() as u32;
    let points = [-0.5 * height, 0.5 * height]
        .iter()
        .flat_map(|z| outline.iter().map(move |vertex| [vertex[0], vertex[1], *z]))
        .collect();
    let mut indices = Vec::with_capacity(12 * outline.len());
    for k in 1..count - 1 {
        // Counter-clockwise seen from +z on the top, from -z on the bottom.
        indices.extend_from_slice(&[count, count + k, count + k + 1]);
        indices.extend_from_slice(&[0, k + 1, k]);
    }
    for k in 0..count {
        let next = (k + 1) % count;
        indices.extend_from_slice(&[k, next, count + next, k, count + next, count + k]);
    }
    (points, indices)
}

/// A primitive in a body frame.
enum Part {
    Sphere { pose: Pose, diameter: f64 },
    Cylinder { pose: Pose, size: [f64; 3] },
    Triangles { pose: Pose, points: Vec<[f64; 3]>, indices: Vec<u32> },
}

/// Position and unit quaternion `[w, x, y, z]`.
#[derive(Clone, Copy)]
struct Pose {
    position: [f64; 3],
    orientation: [f64; 4],
}

impl Pose {
    fn identity() -> Self {
        Pose { position: [0.0; 3], orientation: [1.0, 0.0, 0.0, 0.0] }
    }

    /// This pose (a body's, in the lab) applied to `inner` (a part's, in the body).
    fn compose(&self, inner: &Pose) -> Pose {
        let rotated = rotate(self.orientation, inner.position);
        Pose {
            position: [self.position[0] + rotated[0], self.position[1] + rotated[1], self.position[2] + rotated[2]],
            orientation: quaternion_product(self.orientation, inner.orientation),
        }
    }

    fn to_json(self) -> JsonPose {
        let [w, x, y, z] = self.orientation;
        JsonPose {
            position: Vector3 { x: self.position[0], y: self.position[1], z: self.position[2] },
            orientation: Quaternion { x, y, z, w },
        }
    }
}

/// The unit quaternion turning +x onto the direction `e` (the arrow primitive points along +x).
fn quaternion_from_x_to(e: [f64; 3]) -> [f64; 4] {
    // Scale first so that squaring cannot overflow.
    let largest = e[0].abs().max(e[1].abs()).max(e[2].abs());
    if largest == 0.0 || !largest.is_finite() {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let scaled = [e[0] / largest, e[1] / largest, e[2] / largest];
    let length = (scaled[0] * scaled[0] + scaled[1] * scaled[1] + scaled[2] * scaled[2]).sqrt();
    let unit = [scaled[0] / length, scaled[1] / length, scaled[2] / length];
    // Half-way quaternion: (1 + x.e, x cross e), normalized; degenerate when e = -x.
    let w = 1.0 + unit[0];
    let q = [w, 0.0, -unit[2], unit[1]];
    let norm = (q[0] * q[0] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if norm < 1e-12 {
        return [0.0, 0.0, 0.0, 1.0];
    }
    [q[0] / norm, 0.0, q[2] / norm, q[3] / norm]
}

#[derive(Serialize)]
struct Time {
    sec: u64,
    nsec: u32,
}

impl Time {
    fn from_nanoseconds(nanoseconds: u64) -> Self {
        Time { sec: nanoseconds / 1_000_000_000, nsec: (nanoseconds % 1_000_000_000) as u32 }
    }
}

#[derive(Serialize)]
struct Duration {
    sec: i64,
    nsec: u32,
}

#[derive(Serialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Serialize)]
struct Vector2 {
    x: f64,
    y: f64,
}

#[derive(Serialize)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Serialize)]
struct JsonPose {
    position: Vector3,
    orientation: Quaternion,
}

#[derive(Serialize, Clone, Copy)]
struct Color {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

const SQUIRMER_COLOR: Color = Color { r: 0.25, g: 0.55, b: 0.95, a: 0.6 };
const ARROW_COLOR: Color = Color { r: 1.0, g: 0.5, b: 0.1, a: 1.0 };
const OBSTACLE_COLOR: Color = Color { r: 0.6, g: 0.6, b: 0.6, a: 0.85 };

#[derive(Serialize)]
struct Sphere {
    pose: JsonPose,
    size: Vector3,
    color: Color,
}

/// A triangle list: every three `indices` name one triangle's `points`.
#[derive(Serialize)]
struct TriangleList {
    pose: JsonPose,
    points: Vec<Vector3>,
    color: Color,
    colors: Vec<Unused>,
    indices: Vec<u32>,
}

#[derive(Serialize)]
struct Cylinder {
    pose: JsonPose,
    size: Vector3,
    bottom_scale: f64,
    top_scale: f64,
    color: Color,
}

#[derive(Serialize)]
struct Arrow {
    pose: JsonPose,
    shaft_length: f64,
    shaft_diameter: f64,
    head_length: f64,
    head_diameter: f64,
    color: Color,
}

/// Primitive kinds squirm never emits; serialized as empty arrays because the schema lists
/// every field of a scene entity.
#[derive(Serialize)]
enum Unused {}

#[derive(Serialize)]
struct SceneEntity {
    timestamp: Time,
    frame_id: &'static str,
    id: &'static str,
    lifetime: Duration,
    frame_locked: bool,
    metadata: Vec<Unused>,
    arrows: Vec<Arrow>,
    cubes: Vec<Unused>,
    spheres: Vec<Sphere>,
    cylinders: Vec<Cylinder>,
    lines: Vec<Unused>,
    triangles: Vec<TriangleList>,
    texts: Vec<Unused>,
    models: Vec<Unused>,
}

impl SceneEntity {
    fn new(id: &'static str, log_time: u64) -> Self {
        SceneEntity {
            timestamp: Time::from_nanoseconds(log_time),
            frame_id: FRAME,
            id,
            lifetime: Duration { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

#[derive(Serialize)]
struct SceneUpdate {
    deletions: Vec<Unused>,
    entities: Vec<SceneEntity>,
}

/// The lab frame every Foxglove message is drawn in.
const FRAME: &str = "world";

/// `/foxglove/scene` update replacing entity `squirmers`: a sphere of diameter 2a per squirmer
/// and an arrow along its swimming direction from its centre, poking out of the sphere.
pub(crate) fn particles_scene(record: &ParticlesRecord, radius: f64, log_time: u64) -> Vec<u8> {
    let mut entity = SceneEntity::new("squirmers", log_time);
    for particle in &record.particles {
        let position = particle.position;
        entity.spheres.push(Sphere {
            pose: Pose { position, orientation: [1.0, 0.0, 0.0, 0.0] }.to_json(),
            size: Vector3 { x: 2.0 * radius, y: 2.0 * radius, z: 2.0 * radius },
            color: SQUIRMER_COLOR,
        });
        entity.arrows.push(Arrow {
            pose: Pose { position, orientation: quaternion_from_x_to(particle.orientation) }.to_json(),
            shaft_length: 1.1 * radius,
            shaft_diameter: 0.2 * radius,
            head_length: 0.5 * radius,
            head_diameter: 0.4 * radius,
            color: ARROW_COLOR,
        });
    }
    serialize(&SceneUpdate { deletions: Vec::new(), entities: vec![entity] })
}

/// `/foxglove/scene` update replacing entity `obstacles`; `shapes[i]` is the shape of
/// `record.obstacles[i]` (the caller checks the counts agree).
pub(crate) fn obstacles_scene(record: &ObstaclesRecord, shapes: &[BodyShape], log_time: u64) -> Vec<u8> {
    let mut entity = SceneEntity::new("obstacles", log_time);
    for (obstacle, shape) in record.obstacles.iter().zip(shapes) {
        let body = Pose { position: obstacle.position, orientation: obstacle.quaternion };
        for part in obstacle_parts(shape) {
            match part {
                Part::Sphere { pose, diameter } => entity.spheres.push(Sphere {
                    pose: body.compose(&pose).to_json(),
                    size: Vector3 { x: diameter, y: diameter, z: diameter },
                    color: OBSTACLE_COLOR,
                }),
                Part::Cylinder { pose, size } => entity.cylinders.push(Cylinder {
                    pose: body.compose(&pose).to_json(),
                    size: Vector3 { x: size[0], y: size[1], z: size[2] },
                    bottom_scale: 1.0,
                    top_scale: 1.0,
                    color: OBSTACLE_COLOR,
                }),
                Part::Triangles { pose, points, indices } => entity.triangles.push(TriangleList {
                    pose: body.compose(&pose).to_json(),
                    points: points.iter().map(|point| Vector3 { x: point[0], y: point[1], z: point[2] }).collect(),
                    color: OBSTACLE_COLOR,
                    colors: Vec::new(),
                    indices,
                }),
            }
        }
    }
    serialize(&SceneUpdate { deletions: Vec::new(), entities: vec![entity] })
}

#[derive(Serialize)]
struct PackedElementField {
    name: &'static str,
    offset: u32,
    #[serde(rename = "type")]
    numeric_type: u8,
}

/// `NumericType.FLOAT64` of the Foxglove schemas.
const FLOAT64: u8 = 8;

#[derive(Serialize)]
struct Grid {
    timestamp: Time,
    frame_id: &'static str,
    pose: JsonPose,
    column_count: u32,
    cell_size: Vector2,
    row_stride: u32,
    cell_stride: u32,
    fields: Vec<PackedElementField>,
    data: String,
}

/// `/foxglove/grid/<name>`: the plane as a grid whose columns run along the first in-plane axis
/// (the record's index order is already Foxglove's row-major order), each cell holding
/// float64 `u, v, w, p, solid`. The pose puts the grid's corner half a cell before sample
/// (0, 0) and turns the grid's x-y plane onto the record's plane.
pub(crate) fn plane_grid(record: &FieldPlaneRecord, log_time: u64) -> Vec<u8> {
    const FIELDS: [&str; 5] = ["u", "v", "w", "p", "solid"];
    let half = std::f64::consts::FRAC_1_SQRT_2;
    // Quaternions [w, x, y, z] taking grid (x, y) onto the plane's (first, second) axes.
    let orientation = match record.normal {
        Axis::X => [0.5, 0.5, 0.5, 0.5],
        Axis::Y => [half, half, 0.0, 0.0],
        Axis::Z => [1.0, 0.0, 0.0, 0.0],
    };
    let [first, second] = record.normal.in_plane();
    let mut corner = record.origin;
    corner[first] -= 0.5 * record.spacing;
    corner[second] -= 0.5 * record.spacing;
    let samples = record;
    let count = samples.u.len();
    let mut cells = Vec::with_capacity(count * FIELDS.len());
    for index in 0..count {
        cells.extend_from_slice(&[
            samples.u[index],
            samples.v[index],
            samples.w[index],
            samples.p[index],
            samples.solid[index],
        ]);
    }
    let cell_stride = (8 * FIELDS.len()) as u32;
    let grid = Grid {
        timestamp: Time::from_nanoseconds(log_time),
        frame_id: FRAME,
        pose: Pose { position: corner, orientation }.to_json(),
        column_count: record.size[0],
        cell_size: Vector2 { x: record.spacing, y: record.spacing },
        row_stride: cell_stride.saturating_mul(record.size[0]),
        cell_stride,
        fields: FIELDS
            .iter()
            .enumerate()
            .map(|(slot, name)| PackedElementField { name, offset: 8 * slot as u32, numeric_type: FLOAT64 })
            .collect(),
        data: encode_f64s(&cells),
    };
    serialize(&grid)
}

fn serialize<T: Serialize>(value: &T) -> Vec<u8> {
    // These types hold only numbers, strings and vectors of them: serialization cannot fail.
    serde_json::to_vec(value).expect("Foxglove message serializes")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() < 1e-12)
    }

    #[test]
    fn arrow_quaternion_turns_x_onto_the_direction() {
        // Tolerance 1e-12: a few roundings of unit-size numbers.
        for e in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.6, -0.8, 0.0]] {
            assert!(close(rotate(quaternion_from_x_to(e), [1.0, 0.0, 0.0]), e), "{e:?}");
        }
    }

    #[test]
    fn grid_orientations_map_grid_axes_onto_the_plane_axes() {
        let half = std::f64::consts::FRAC_1_SQRT_2;
        let x_plane = [0.5, 0.5, 0.5, 0.5];
        assert!(close(rotate(x_plane, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        assert!(close(rotate(x_plane, [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]));
        let y_plane = [half, half, 0.0, 0.0];
        assert!(close(rotate(y_plane, [1.0, 0.0, 0.0]), [1.0, 0.0, 0.0]));
        assert!(close(rotate(y_plane, [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]));
    }
}
