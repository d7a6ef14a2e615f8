//! Body-frame geometry of the obstacles of Sec. III C (Fig. 11a of Lin & Gao 2019): a sphere, a
//! short circular cylinder (CC) and a wedge-like cylinder (WC).
//!
//! Body frame: the origin is the body's centroid (centre of volume); the z axis is the cylinder or
//! wedge axis, the height running from `-height/2` to `+height/2`.
//!
//! The wedge is a chevron: two straight arms of length `arm_length` and thickness `thickness`
//! joined at an apex, symmetric about the body x axis, opening by `opening_angle` between their
//! outer edges. Its apex points along body **-x** and its two arms open towards **+x**, so the
//! concave inner cusp (where Fig. 13 shows the squirmers pile up) faces +x. This follows the
//! paper's Fig. 12: the angle theta is measured from the axis of symmetry, and the wedge migrates
//! apex first, with p_theta peaked between pi/2 and 3pi/2 (at 2pi/3 and 4pi/3); so theta = 0
//! (body +x) points into the opening and theta = pi (body -x) points at the apex.
//!
//! The cross section of the wedge is the hexagon bounded by the two outer edges (from the apex
//! along the directions (cos g/2, +-sin g/2), g the opening angle), the two inner edges (the outer edges moved inwards by the thickness, meeting at the cusp
//! `thickness / sin(g/2)` behind the apex) and the two square end caps. Its area is
//! `thickness * (2 arm_length - thickness * cot(g/2))`.
//!
//! Signed distances are exact Euclidean distances (negative inside) for all three shapes: the
//! sphere by formula, the cylinder and the wedge as an exact 2-D distance (circle, or polygon by
//! closest edge) combined with the exact extrusion rule along z.

use super::vector::{norm, scale};
use std::f64::consts::PI;

/// Shape and size of an obstacle in its own body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BodyShape {
    /// A sphere of the given radius.
    Sphere { radius: f64 },
    /// A short circular cylinder with its axis along body z.
    Cylinder { radius: f64, height: f64 },
    /// A wedge-like cylinder (chevron cross section extruded along body z), apex towards -x.
    Wedge { arm_length: f64, thickness: f64, opening_angle_radians: f64, height: f64 },
}

/// One element of a sampled surface: its centre, unit outward normal and area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceSample {
    /// Centre of the element, body frame.
    pub point: [f64; 3],
    /// Unit outward normal.
    pub normal: [f64; 3],
    /// Area of the element.
    pub area: f64,
}

impl BodyShape {
    /// Height along body z (the diameter for a sphere).
    pub fn height(&self) -> f64 {
        match *self {
            BodyShape::Sphere { radius } => 2.0 * radius,
            BodyShape::Cylinder { height, .. } | BodyShape::Wedge { height, .. } => height,
        }
    }

    /// Volume: 4/3 pi R^3, pi R^2 h, or the chevron's area times h.
    pub fn volume(&self) -> f64 {
        match *self {
            BodyShape::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
            BodyShape::Cylinder { radius, height } => PI * radius * radius * height,
            BodyShape::Wedge { height, .. } => polygon_area(&self.wedge_outline()) * height,
        }
    }

    /// Radius of the smallest circle about the body origin, in the body x-y plane, that holds the
    /// body.
    pub fn in_plane_extent(&self) -> f64 {
        match *self {
            BodyShape::Sphere { radius } | BodyShape::Cylinder { radius, .. } => radius,
            BodyShape::Wedge { .. } => self.wedge_outline().iter().map(|v| libm::hypot(v[0], v[1])).fold(0.0, f64::max),
        }
    }

    /// The cross section in the body x-y plane through the origin as a closed counter-clockwise
    /// polygon (the first vertex is not repeated); curved outlines use `segments` vertices.
    pub fn in_plane_outline(&self, segments: usize) -> Vec<[f64; 2]> {
        match *self {
            BodyShape::Sphere { radius } | BodyShape::Cylinder { radius, .. } => {
                let segments = segments.max(3);
                (0..segments)
                    .map(|k| {
                        let angle = 2.0 * PI * k as f64 / segments as f64;
                        [radius * libm::cos(angle), radius * libm::sin(angle)]
                    })
                    .collect()
            }
            BodyShape::Wedge { .. } => self.wedge_outline(),
        }
    }

    /// Signed Euclidean distance from the surface, negative inside (exact for every shape).
    pub fn signed_distance(&self, p_body: [f64; 3]) -> f64 {
        self.distance_and_normal(p_body).0
    }

    /// Unit outward normal: the gradient of the signed distance (at a point outside, the direction
    /// from the closest surface point; at a point on an edge or inside, that of the nearest face).
    pub fn outward_normal(&self, p_body: [f64; 3]) -> [f64; 3] {
        self.distance_and_normal(p_body).1
    }

    /// Signed distance and its gradient (unit outward normal) in one evaluation.
    pub fn distance_and_normal(&self, p: [f64; 3]) -> (f64, [f64; 3]) {
        match *self {
            BodyShape::Sphere { radius } => {
                let length = norm(p);
                let normal = if length > 0.0 { scale(p, 1.0 / length) } else { [1.0, 0.0, 0.0] };
                (length - radius, normal)
            }
            BodyShape::Cylinder { radius, height } => {
                let planar = libm::hypot(p[0], p[1]);
                let direction = if planar > 0.0 { [p[0] / planar, p[1] / planar] } else { [1.0, 0.0] };
                extrude(planar - radius, direction, p[2], height)
            }
            BodyShape::Wedge { height, .. } => {
                let (distance, direction) = polygon_distance(&self.wedge_outline(), [p[0], p[1]]);
                extrude(distance, direction, p[2], height)
            }
        }
    }

    /// Elements covering the whole closed surface, each about `spacing` across: for the cylinder
    /// and the wedge the side faces (the in-plane perimeter times layers along z, the part that
    /// matters for Eq. 33 in a monolayer) and both end caps; for the sphere a golden-spiral set of
    /// equal-area elements. The areas sum to the exact surface area (side faces and caps are cut
    /// into straight-edged pieces whose areas are exact); `sum(normal * area)` vanishes.
    pub fn surface_samples(&self, spacing: f64) -> Vec<SurfaceSample> {
        let spacing = if spacing.is_finite() && spacing > 0.0 { spacing } else { 1.0 };
        match *self {
            BodyShape::Sphere { radius } => sphere_samples(radius, spacing),
            BodyShape::Cylinder { radius, height } => {
                let segments = ((2.0 * PI * radius / spacing).ceil() as usize).max(8);
                // Sides on the true circle, caps on rings: both areas exact for the circle.
                let mut samples = Vec::new();
                let layers = layer_count(height, spacing);
                let arc = 2.0 * PI * radius / segments as f64;
                for layer in 0..layers {
                    let z = -0.5 * height + (layer as f64 + 0.5) * height / layers as f64;
                    for k in 0..segments {
                        let angle = 2.0 * PI * (k as f64 + 0.5) / segments as f64;
                        let (sin, cos) = (libm::sin(angle), libm::cos(angle));
                        samples.push(SurfaceSample {
                            point: [radius * cos, radius * sin, z],
                            normal: [cos, sin, 0.0],
                            area: arc * height / layers as f64,
                        });
                    }
                }
                for (z, normal_z) in [(0.5 * height, 1.0), (-0.5 * height, -1.0)] {
                    samples.extend(disc_samples(radius, spacing, z, normal_z));
                }
                samples
            }
            BodyShape::Wedge { height, .. } => {
                let outline = self.wedge_outline();
                let mut samples = side_samples(&outline, height, spacing);
                // The chevron is two convex trapezoids meeting along the axis: apex, cusp and an arm.
                let [apex, lower_outer, lower_inner, cusp, upper_inner, upper_outer] =
                    [outline[0], outline[1], outline[2], outline[3], outline[4], outline[5]];
                for (z, normal_z) in [(0.5 * height, 1.0), (-0.5 * height, -1.0)] {
                    samples.extend(quad_samples([apex, lower_outer, lower_inner, cusp], spacing, z, normal_z));
                    samples.extend(quad_samples([apex, cusp, upper_inner, upper_outer], spacing, z, normal_z));
                }
                samples
            }
        }
    }

    /// The wedge's cross section, counter-clockwise, centroid at the origin: apex, lower outer end,
    /// lower inner end, cusp, upper inner end, upper outer end. Empty for other shapes.
    fn wedge_outline(&self) -> Vec<[f64; 2]> {
        let BodyShape::Wedge { arm_length, thickness, opening_angle_radians, .. } = *self else {
            return Vec::new();
        };
        let half = 0.5 * opening_angle_radians;
        let (sin, cos) = (libm::sin(half), libm::cos(half));
        // Arm directions from the apex, and the inward (towards the axis) normals of the arms.
        let upper = [cos, sin];
        let lower = [cos, -sin];
        let upper_inward = [sin, -cos];
        let lower_inward = [sin, cos];
        let at = |direction: [f64; 2], length: f64, inward: [f64; 2], depth: f64| {
            [direction[0] * length + inward[0] * depth, direction[1] * length + inward[1] * depth]
        };
        let raw = vec![
            [0.0, 0.0],
            at(lower, arm_length, lower_inward, 0.0),
            at(lower, arm_length, lower_inward, thickness),
            [thickness / sin, 0.0],
            at(upper, arm_length, upper_inward, thickness),
            at(upper, arm_length, upper_inward, 0.0),
        ];
        let centroid = polygon_centroid(&raw);
        raw.iter().map(|v| [v[0] - centroid[0], v[1] - centroid[1]]).collect()
    }
}

/// Exact distance to a prism of height `height` (|z| <= height/2) from the exact in-plane
/// distance `planar` of its cross section and that distance's unit gradient `direction`.
fn extrude(planar: f64, direction: [f64; 2], z: f64, height: f64) -> (f64, [f64; 3]) {
    let axial = z.abs() - 0.5 * height;
    let axial_sign = if z < 0.0 { -1.0 } else { 1.0 };
    if planar > 0.0 && axial > 0.0 {
        let distance = libm::hypot(planar, axial);
        let normal =
            [direction[0] * planar / distance, direction[1] * planar / distance, axial_sign * axial / distance];
        (distance, normal)
    } else if planar >= axial {
        (planar, [direction[0], direction[1], 0.0])
    } else {
        (axial, [0.0, 0.0, axial_sign])
    }
}

fn polygon_area(vertices: &[[f64; 2]]) -> f64 {
    let mut twice = 0.0;
    for (k, a) in vertices.iter().enumerate() {
        let b = vertices[(k + 1) % vertices.len()];
        twice += a[0] * b[1] - b[0] * a[1];
    }
    0.5 * twice
}

fn polygon_centroid(vertices: &[[f64; 2]]) -> [f64; 2] {
    let area = polygon_area(vertices);
    let (mut x, mut y) = (0.0, 0.0);
    for (k, a) in vertices.iter().enumerate() {
        let b = vertices[(k + 1) % vertices.len()];
        let cross = a[0] * b[1] - b[0] * a[1];
        x += (a[0] + b[0]) * cross;
        y += (a[1] + b[1]) * cross;
    }
    [x / (6.0 * area), y / (6.0 * area)]
}

/// Exact signed distance to a simple counter-clockwise polygon and its unit gradient.
fn polygon_distance(vertices: &[[f64; 2]], p: [f64; 2]) -> (f64, [f64; 2]) {
    let mut best = f64::INFINITY;
    let mut best_offset = [0.0, 0.0];
    let mut best_edge_normal = [1.0, 0.0];
    let mut inside = false;
    for (k, a) in vertices.iter().enumerate() {
        let b = vertices[(k + 1) % vertices.len()];
        let edge = [b[0] - a[0], b[1] - a[1]];
        let to_point = [p[0] - a[0], p[1] - a[1]];
        let length_squared = edge[0] * edge[0] + edge[1] * edge[1];
        let t = ((to_point[0] * edge[0] + to_point[1] * edge[1]) / length_squared).clamp(0.0, 1.0);
        let offset = [to_point[0] - t * edge[0], to_point[1] - t * edge[1]];
        let distance = libm::hypot(offset[0], offset[1]);
        if distance < best {
            best = distance;
            best_offset = offset;
            let length = length_squared.sqrt();
            best_edge_normal = [edge[1] / length, -edge[0] / length];
        }
        // Crossing test along +x for the inside/outside decision.
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let crossing = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * edge[0];
            if p[0] < crossing {
                inside = !inside;
            }
        }
    }
    let sign = if inside { -1.0 } else { 1.0 };
    let direction = if best > 1e-12 * (1.0 + p[0].abs() + p[1].abs()) {
        [sign * best_offset[0] / best, sign * best_offset[1] / best]
    } else {
        best_edge_normal
    };
    (sign * best, direction)
}

fn layer_count(height: f64, spacing: f64) -> usize {
    ((height / spacing).ceil() as usize).max(1)
}

fn sphere_samples(radius: f64, spacing: f64) -> Vec<SurfaceSample> {
    let area = 4.0 * PI * radius * radius;
    let count = ((area / (spacing * spacing)).ceil() as usize).max(12);
    let golden_angle = PI * (3.0 - 5.0_f64.sqrt());
    (0..count)
        .map(|k| {
            let z = 1.0 - (2.0 * k as f64 + 1.0) / count as f64;
            let ring = (1.0 - z * z).max(0.0).sqrt();
            let angle = golden_angle * k as f64;
            let normal = [ring * libm::cos(angle), ring * libm::sin(angle), z];
            SurfaceSample { point: scale(normal, radius), normal, area: area / count as f64 }
        })
        .collect()
}

/// Side faces of a prism: each edge of the outline cut into pieces about `spacing` long, times
/// layers along z.
fn side_samples(outline: &[[f64; 2]], height: f64, spacing: f64) -> Vec<SurfaceSample> {
    let layers = layer_count(height, spacing);
    let layer_height = height / layers as f64;
    let mut samples = Vec::new();
    for (k, a) in outline.iter().enumerate() {
        let b = outline[(k + 1) % outline.len()];
        let edge = [b[0] - a[0], b[1] - a[1]];
        let length = libm::hypot(edge[0], edge[1]);
        let pieces = ((length / spacing).ceil() as usize).max(1);
        let normal = [edge[1] / length, -edge[0] / length, 0.0];
        for piece in 0..pieces {
            let t = (piece as f64 + 0.5) / pieces as f64;
            for layer in 0..layers {
                let z = -0.5 * height + (layer as f64 + 0.5) * layer_height;
                samples.push(SurfaceSample {
                    point: [a[0] + t * edge[0], a[1] + t * edge[1], z],
                    normal,
                    area: length / pieces as f64 * layer_height,
                });
            }
        }
    }
    samples
}

/// An end cap of a circular cylinder: rings of width about `spacing`, each cut into sectors.
fn disc_samples(radius: f64, spacing: f64, z: f64, normal_z: f64) -> Vec<SurfaceSample> {
    let rings = ((radius / spacing).ceil() as usize).max(1);
    let mut samples = Vec::new();
    for ring in 0..rings {
        let inner = radius * ring as f64 / rings as f64;
        let outer = radius * (ring + 1) as f64 / rings as f64;
        let middle = 0.5 * (inner + outer);
        let sectors = ((2.0 * PI * middle / spacing).ceil() as usize).max(1);
        let area = PI * (outer * outer - inner * inner) / sectors as f64;
        for sector in 0..sectors {
            let angle = 2.0 * PI * (sector as f64 + 0.5) / sectors as f64;
            samples.push(SurfaceSample {
                point: [middle * libm::cos(angle), middle * libm::sin(angle), z],
                normal: [0.0, 0.0, normal_z],
                area,
            });
        }
    }
    samples
}

/// A convex quadrilateral cut by its bilinear parametrisation into straight-edged cells about
/// `spacing` across; each cell's area is exact (shoelace), so they sum to the quadrilateral's.
fn quad_samples(corners: [[f64; 2]; 4], spacing: f64, z: f64, normal_z: f64) -> Vec<SurfaceSample> {
    let side = |a: [f64; 2], b: [f64; 2]| libm::hypot(b[0] - a[0], b[1] - a[1]);
    let along = side(corners[0], corners[1]).max(side(corners[3], corners[2]));
    let across = side(corners[1], corners[2]).max(side(corners[0], corners[3]));
    let cells_along = ((along / spacing).ceil() as usize).max(1);
    let cells_across = ((across / spacing).ceil() as usize).max(1);
    let map = |s: f64, t: f64| {
        let mut point = [0.0, 0.0];
        let weights = [(1.0 - s) * (1.0 - t), s * (1.0 - t), s * t, (1.0 - s) * t];
        for (corner, weight) in corners.iter().zip(weights) {
            point[0] += weight * corner[0];
            point[1] += weight * corner[1];
        }
        point
    };
    let mut samples = Vec::new();
    for i in 0..cells_along {
        for j in 0..cells_across {
            let (s0, s1) = (i as f64 / cells_along as f64, (i + 1) as f64 / cells_along as f64);
            let (t0, t1) = (j as f64 / cells_across as f64, (j + 1) as f64 / cells_across as f64);
            let cell = [map(s0, t0), map(s1, t0), map(s1, t1), map(s0, t1)];
            let centre = map(0.5 * (s0 + s1), 0.5 * (t0 + t1));
            samples.push(SurfaceSample {
                point: [centre[0], centre[1], z],
                normal: [0.0, 0.0, normal_z],
                area: polygon_area(&cell).abs(),
            });
        }
    }
    samples
}
