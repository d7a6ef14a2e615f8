//! Body-frame geometry of the obstacles: exact signed distances, analytic volumes and areas,
//! unit normals, the wedge's orientation (apex along body -x) and configuration errors.

use squirm::config::{Config, ConfigError, ObstacleShape, WedgeSize};
use squirm::geometry::BodyShape;

mod replay_support;
use replay_support::SplitMix64;

fn random_point(random: &mut SplitMix64, half: f64) -> [f64; 3] {
    [
        half * (2.0 * random.uniform() - 1.0),
        half * (2.0 * random.uniform() - 1.0),
        half * (2.0 * random.uniform() - 1.0),
    ]
}

fn wedge(opening_degrees: f64) -> BodyShape {
    ObstacleShape::Wedge(WedgeSize { opening_angle: opening_degrees, ..WedgeSize::default() }).body_shape()
}

#[test]
fn sphere_and_cylinder_distances_match_their_formulas() {
    let mut random = SplitMix64(11);
    let sphere = BodyShape::Sphere { radius: 2.5 };
    let cylinder = BodyShape::Cylinder { radius: 3.0, height: 2.0 };
    for _ in 0..2000 {
        let p = random_point(&mut random, 6.0);
        let length = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        assert!((sphere.signed_distance(p) - (length - 2.5)).abs() < 1e-12);
        let radial = (p[0] * p[0] + p[1] * p[1]).sqrt() - 3.0;
        let axial = p[2].abs() - 1.0;
        let expected =
            if radial > 0.0 && axial > 0.0 { (radial * radial + axial * axial).sqrt() } else { radial.max(axial) };
        assert!((cylinder.signed_distance(p) - expected).abs() < 1e-12, "cylinder at {p:?}");
    }
}

#[test]
fn normals_are_unit_and_match_the_distance_gradient() {
    let mut random = SplitMix64(12);
    let shapes = [BodyShape::Sphere { radius: 2.0 }, BodyShape::Cylinder { radius: 3.0, height: 2.0 }, wedge(60.0)];
    for shape in shapes {
        for _ in 0..500 {
            let p = random_point(&mut random, 8.0);
            let normal = shape.outward_normal(p);
            let length = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
            assert!((length - 1.0).abs() < 1e-12, "{shape:?} at {p:?}");
            // Central differences agree away from kinks of the distance (where they would not).
            let h = 1e-6;
            let mut gradient = [0.0; 3];
            for axis in 0..3 {
                let (mut plus, mut minus) = (p, p);
                plus[axis] += h;
                minus[axis] -= h;
                gradient[axis] = (shape.signed_distance(plus) - shape.signed_distance(minus)) / (2.0 * h);
            }
            let gradient_length = (gradient.iter().map(|g| g * g).sum::<f64>()).sqrt();
            if shape.signed_distance(p) > 0.0 && (gradient_length - 1.0).abs() < 1e-6 {
                for axis in 0..3 {
                    assert!((gradient[axis] - normal[axis]).abs() < 1e-4, "{shape:?} at {p:?}");
                }
            }
        }
    }
}

#[test]
fn wedge_volume_is_its_analytic_area_times_height() {
    for opening in [30.0_f64, 60.0, 90.0, 120.0] {
        let shape = wedge(opening);
        let half = (0.5 * opening).to_radians();
        let area = 1.0 * (2.0 * 6.0 - 1.0 / half.tan());
        assert!((shape.volume() - area * 2.0).abs() < 1e-10 * area, "opening {opening}");
    }
    let cylinder = BodyShape::Cylinder { radius: 3.0, height: 2.0 };
    assert!((cylinder.volume() - std::f64::consts::PI * 18.0).abs() < 1e-12);
}

#[test]
fn wedge_apex_points_along_minus_x_and_opens_towards_plus_x() {
    let shape = wedge(60.0);
    let outline = shape.in_plane_outline(0);
    let apex = outline.iter().fold([f64::INFINITY, 0.0], |best, v| if v[0] < best[0] { *v } else { best });
    assert!(apex[1].abs() < 1e-12, "the apex lies on the axis of symmetry");
    // Along -x beyond the apex the nearest surface point is the apex itself.
    let probe = [apex[0] - 2.0, 0.0, 0.0];
    assert!((shape.signed_distance(probe) - 2.0).abs() < 1e-12);
    // Inside the opening (+x of the cusp, between the arms) is fluid; the arms are solid.
    let extent = shape.in_plane_extent();
    assert!(shape.signed_distance([apex[0] + 0.5 * extent + 2.0, 0.0, 0.0]) > 0.0);
    let half = 30.0_f64.to_radians();
    let arm_middle = [apex[0] + 3.0 * half.cos() + 0.5 * half.sin(), 3.0 * half.sin() - 0.5 * half.cos(), 0.0];
    assert!((shape.signed_distance(arm_middle) + 0.5).abs() < 1e-12, "mid-arm is half a thickness deep");
    // The body origin is the centroid: the cap samples' first moment vanishes.
    let samples = shape.surface_samples(0.2);
    let (mut moment, mut area) = ([0.0; 2], 0.0);
    for sample in samples.iter().filter(|s| s.normal[2] > 0.5) {
        moment[0] += sample.point[0] * sample.area;
        moment[1] += sample.point[1] * sample.area;
        area += sample.area;
    }
    assert!(moment[0].abs() < 1e-2 * area && moment[1].abs() < 1e-9 * area, "centroid {moment:?} / {area}");
}

#[test]
fn surface_samples_cover_the_analytic_areas_with_unit_normals() {
    let opening = 60.0_f64;
    let half = (0.5 * opening).to_radians();
    let (arm, thickness, height) = (6.0, 1.0, 2.0);
    let cusp_depth = thickness / half.tan();
    let wedge_perimeter = 2.0 * (arm + thickness + arm - cusp_depth);
    let wedge_area = thickness * (2.0 * arm - cusp_depth);
    let pi = std::f64::consts::PI;
    let cases = [
        (BodyShape::Cylinder { radius: 3.0, height }, 2.0 * pi * 3.0 * height, 2.0 * pi * 9.0),
        (wedge(opening), wedge_perimeter * height, 2.0 * wedge_area),
        (BodyShape::Sphere { radius: 2.0 }, 0.0, 4.0 * pi * 4.0),
    ];
    for (shape, side, caps) in cases {
        for spacing in [0.1, 0.25, 0.7] {
            let samples = shape.surface_samples(spacing);
            let mut flux = [0.0; 3];
            let (mut side_sum, mut cap_sum) = (0.0, 0.0);
            for sample in &samples {
                let n = sample.normal;
                assert!(((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() - 1.0).abs() < 1e-12);
                assert!(sample.area > 0.0);
                if n[2].abs() < 1e-12 && !matches!(shape, BodyShape::Sphere { .. }) {
                    side_sum += sample.area;
                } else {
                    cap_sum += sample.area;
                }
                for axis in 0..3 {
                    flux[axis] += n[axis] * sample.area;
                }
                // Every sample lies on the surface.
                assert!(shape.signed_distance(sample.point).abs() < 1e-9, "{shape:?}: {sample:?}");
            }
            assert!((side_sum - side).abs() <= 0.01 * side.max(1e-300), "{shape:?} side {side_sum} vs {side}");
            assert!((cap_sum - caps).abs() <= 0.01 * caps, "{shape:?} caps/sphere {cap_sum} vs {caps}");
            let total = side + caps;
            for component in flux {
                assert!(component.abs() < 0.01 * total, "{shape:?}: closed surface flux {flux:?}");
            }
        }
    }
}

/// A box with one wedge whose table holds `keys` besides its shape and centre.
fn wedge_case(keys: &str) -> Result<Config, ConfigError> {
    let text = format!(
        "[domain]\nlength = [32.0, 32.0, 8.0]\ncells = [64, 64, 16]\n\
         [[obstacles]]\nshape = \"wedge\"\ncenter = [16.0, 16.0, 4.0]\n{keys}\n"
    );
    Config::from_toml_with_overrides(&text, &[])
}

#[test]
fn bad_wedge_configurations_name_their_key() {
    let config = wedge_case("").expect("the defaults make a valid wedge");
    assert_eq!(config.obstacles[0].shape, ObstacleShape::Wedge(WedgeSize::default()));
    assert_eq!(wedge_case("opening_angle = 180.0").unwrap_err().key, "obstacles[0].opening_angle");
    assert_eq!(wedge_case("opening_angle = 20.0\narm_length = 2.0").unwrap_err().key, "obstacles[0].arm_length");
    assert_eq!(wedge_case("arm_length = nan").unwrap_err().key, "obstacles[0].arm_length");
    let unused = wedge_case("radius = 2.0").unwrap_err();
    assert!(unused.key == "obstacles[0]" && unused.message.contains("unknown field `radius`"), "{unused}");
}
