//! The wedge drawn on `/foxglove/scene` is the wedge the solver uses: a run's obstacle entity,
//! taken back into the body frame through the `/obstacles` pose of the same step, is a closed,
//! outward-wound mesh whose every vertex lies on the surface of the body's own signed distance
//! (`BodyShape::signed_distance`), whose faces point along its outward normal, and whose volume
//! is the body's volume. (The earlier drawing, two boxes centred on the outer edges, left 40% of
//! the wedge out and drew fluid as solid.)

use serde_json::Value;
use squirm::config::Config;
use squirm::geometry::{rotate, rotate_inverse};
use std::collections::BTreeMap;
use std::process::Command;

const CASE: &str = r#"
[domain]
length = [12.0, 12.0, 3.0]
cells = [48, 48, 12]
boundary = ["periodic", "periodic", "wall"]
[time]
dt = 0.005
steps = 2
[squirmers]
confine = "monolayer"
[[squirmers.list]]
position = [2.0, 2.0, 1.5]
orientation = [1.0, 0.0, 0.0]
[[obstacles]]
shape = "wedge"
center = [6.0, 6.0, 1.5]
arm_length = 3.0
thickness = 0.75
opening_angle = 60.0
height = 1.0
angle = 35.0
[output]
log_every = 1
field_every = 2
foxglove = true
"#;

fn vector(value: &Value) -> [f64; 3] {
    let get = |key: &str| value[key].as_f64().expect("a number");
    [get("x"), get("y"), get("z")]
}

fn numbers<const N: usize>(value: &Value) -> [f64; N] {
    let list: Vec<f64> = value.as_array().expect("an array").iter().map(|v| v.as_f64().expect("a number")).collect();
    list.try_into().expect("length")
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[test]
fn the_wedge_drawn_in_the_scene_is_the_wedge_of_the_geometry() {
    let dir = std::env::temp_dir().join(format!("squirm-scene-geometry-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create");
    let config_path = dir.join("wedge.toml");
    std::fs::write(&config_path, CASE).expect("write the case");
    let run = dir.join("run");
    let output = Command::new(env!("CARGO_BIN_EXE_squirm"))
        .arg("run")
        .arg(&config_path)
        .arg("--out")
        .arg(&run)
        .arg("--quiet")
        .output()
        .expect("run squirm");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let config = Config::from_toml_with_overrides(CASE, &[]).expect("the case is valid");
    let shape = config.obstacles[0].shape.body_shape();

    let bytes = std::fs::read(run.join("log/segment-0000.mcap")).expect("read the segment");
    let mut poses = BTreeMap::new();
    let mut drawings = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).expect("MCAP") {
        let message = message.expect("message");
        let payload: Value = serde_json::from_slice(&message.data).expect("JSON");
        match message.channel.topic.as_str() {
            "/obstacles" => {
                let obstacle = &payload["obstacles"][0];
                poses.insert(
                    message.log_time,
                    (numbers::<3>(&obstacle["position"]), numbers::<4>(&obstacle["quaternion"])),
                );
            }
            "/foxglove/scene" if payload["entities"][0]["id"] == "obstacles" => {
                drawings.insert(message.log_time, payload["entities"][0].clone());
            }
            _ => {}
        }
    }
    assert_eq!(drawings.len(), 2, "one obstacle drawing per logged step");
    for (log_time, entity) in &drawings {
        let (position, quaternion) = poses[log_time];
        assert!((quaternion[0] - libm::cos(35f64.to_radians() / 2.0)).abs() < 1e-3, "the wedge is turned");
        let triangles = entity["triangles"].as_array().expect("triangles");
        assert_eq!(triangles.len(), 1);
        assert!(entity["cubes"].as_array().is_some_and(Vec::is_empty));
        let mesh = &triangles[0];
        let mesh_position = vector(&mesh["pose"]["position"]);
        let orientation = vector(&mesh["pose"]["orientation"]);
        let mesh_quaternion =
            [mesh["pose"]["orientation"]["w"].as_f64().expect("w"), orientation[0], orientation[1], orientation[2]];
        // Lab position of each drawn vertex, then back into the body frame of /obstacles.
        let points: Vec<[f64; 3]> = mesh["points"]
            .as_array()
            .expect("points")
            .iter()
            .map(|point| {
                rotate_inverse(quaternion, sub(add(rotate(mesh_quaternion, vector(point)), mesh_position), position))
            })
            .collect();
        // Tolerance 1e-12: a few roundings of numbers of size 10 through two rotations.
        for point in &points {
            assert!(
                shape.signed_distance(*point).abs() < 1e-12,
                "vertex {point:?} is off the surface by {}",
                shape.signed_distance(*point)
            );
        }
        let indices: Vec<usize> =
            mesh["indices"].as_array().expect("indices").iter().map(|i| i.as_u64().expect("index") as usize).collect();
        assert!(!indices.is_empty() && indices.len().is_multiple_of(3));
        // Closed: every edge is used once in each direction.
        let mut edges = BTreeMap::new();
        let mut volume = 0.0;
        for triangle in indices.chunks(3) {
            let [a, b, c] = [points[triangle[0]], points[triangle[1]], points[triangle[2]]];
            for (from, to) in [(triangle[0], triangle[1]), (triangle[1], triangle[2]), (triangle[2], triangle[0])] {
                *edges.entry((from, to)).or_insert(0) += 1;
            }
            let normal = cross(sub(b, a), sub(c, a));
            let area = 0.5 * dot(normal, normal).sqrt();
            assert!(area > 1e-9, "degenerate triangle {triangle:?}");
            let centre = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0];
            let outward = shape.outward_normal(centre);
            assert!(
                dot(normal, outward) / (2.0 * area) > 1.0 - 1e-12,
                "triangle {triangle:?} faces inwards or off the surface"
            );
            volume += dot(a, cross(b, c)) / 6.0;
        }
        for ((from, to), count) in &edges {
            assert_eq!((count, edges.get(&(*to, *from))), (&1, Some(&1)), "edge {from}-{to}: the mesh is not closed");
        }
        assert!((volume - shape.volume()).abs() < 1e-12 * shape.volume(), "volume {volume} vs {}", shape.volume());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
