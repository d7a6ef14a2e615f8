//! Regression: a plane asked for on a cell face was moved to the next cell centre (ask z = 2.0,
//! get 2.25), so the default `mid_z` plane of an even cell count sat half a cell above the
//! monolayer. Planes are now sampled at the requested coordinate, linearly between the two
//! cell-centre layers, and the message records the coordinate sampled. Checked on fields that
//! vary linearly along the normal (which the interpolation reproduces to round-off) and on the
//! solid mask, which is evaluated at the sample point itself.

use squirm::config::Config;
use squirm::simulation::records::FieldPlaneRecord;
use squirm::simulation::{Simulation, observe};

const CASE: &str = r#"
[domain]
length = [4.0, 4.0, 4.0]
cells = [8, 8, 8]
boundary = ["periodic", "periodic", "wall"]
[[obstacles]]
shape = "sphere"
center = [2.0, 2.0, 2.0]
radius = 1.0
motion = "fixed"
[[output.planes]]
name = "face"
normal = "z"
coordinate = 2.0
[[output.planes]]
name = "centre"
normal = "z"
coordinate = 2.25
[[output.planes]]
name = "between"
normal = "x"
coordinate = 1.1
[[output.planes]]
name = "wall"
normal = "z"
coordinate = 0.1
"#;

fn plane<'a>(planes: &'a [FieldPlaneRecord], name: &str) -> &'a FieldPlaneRecord {
    planes.iter().find(|plane| plane.name == name).expect("the plane")
}

#[test]
fn planes_sit_at_the_requested_coordinate() {
    let config = Config::from_toml_with_overrides(CASE, &[]).expect("valid case");
    let mut simulation = Simulation::new(&config).expect("builds");
    let spacing = simulation.grid.spacing;
    // p = z + 10 x at the cell centres; u (on x faces) = z of the cell, so its centred value is z.
    let fluid = &mut simulation.state.fluid;
    let [nx, ny, _] = fluid.pressure.shape;
    for (index, value) in fluid.pressure.data.iter_mut().enumerate() {
        let (i, k) = (index % nx, index / (nx * ny));
        *value = (k as f64 + 0.5) * spacing + 10.0 * (i as f64 + 0.5) * spacing;
    }
    let u = &mut fluid.velocity.components[0];
    let [nx, ny, _] = u.shape;
    for (index, value) in u.data.iter_mut().enumerate() {
        *value = (index / (nx * ny)) as f64 * spacing + 0.5 * spacing;
    }
    let planes = observe::field_planes(&simulation);
    // Tolerance 1e-12: one blend of numbers of size 10.
    for (name, expected) in [("face", 2.0), ("centre", 2.25), ("wall", 0.25)] {
        let record = plane(&planes, name);
        assert_eq!(record.coordinate, expected, "{name}");
        assert_eq!(record.origin[2], expected, "{name}");
        for (p, i) in record.p.iter().zip((0..8).cycle()) {
            assert!((p - expected - 10.0 * (i as f64 + 0.5) * spacing).abs() < 1e-12, "{name}: p {p}");
        }
        for &u in &record.u {
            assert!((u - expected).abs() < 1e-12, "{name}: u {u}");
        }
    }
    let between = plane(&planes, "between");
    assert_eq!(between.coordinate, 1.1);
    for (index, p) in between.p.iter().enumerate() {
        // In-plane axes (y, z): sample index is at z = (index / 8 + 1/2) dx; p = z + 10 * 1.1.
        let z = ((index / 8) as f64 + 0.5) * spacing;
        assert!((p - z - 11.0).abs() < 1e-12, "x plane: p {p} at z {z}");
    }
    // The sphere of radius 1 about (2, 2, 2) cuts z = 2 in a disc of radius 1, z = 2.25 in one
    // of radius sqrt(1 - 1/16): count the in-plane centres inside each.
    for (name, z) in [("face", 2.0f64), ("centre", 2.25)] {
        let solid = &plane(&planes, name).solid;
        let inside = (0..64)
            .filter(|index| {
                let (x, y) = ((index % 8) as f64 * spacing + 0.25, (index / 8) as f64 * spacing + 0.25);
                (x - 2.0).powi(2) + (y - 2.0).powi(2) + (z - 2.0).powi(2) < 1.0
            })
            .count();
        assert_eq!(solid.iter().filter(|value| **value == 1.0).count(), inside, "{name}");
    }
}
