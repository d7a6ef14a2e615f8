//! Collocation point sets (paper Sec. II B and Fig. 1 inset; Sec. III C for obstacles).
//!
//! A sphere is filled by concentric shells of approximately uniform points, the shells a mean
//! spacing h = `forcing.point_spacing` dx apart, the outermost retracted from the surface by
//! `forcing.retraction` dx. Each shell owns the spherical slab between the mid-radii to its
//! neighbours (the outermost reaching the surface), shared equally by its points, so the point
//! volumes sum to the sphere's volume exactly. On each shell the points lie on a Fibonacci
//! lattice ([`ShellLayout::Fibonacci`], the explicit scheme's), or on a Fibonacci-like lattice
//! over one octant mirrored into the other seven ([`ShellLayout::Mirrored`], the implicit
//! scheme's), which keeps the symmetry of an axisymmetric squirmer exactly.
//!
//! An obstacle is filled on a lattice of spacing dx in plane and height/3 through the height
//! (the paper), keeping lattice points at least the retraction inside the body; each point gets
//! an equal share of the body's volume.

use super::PointSet;
use crate::geometry::Vector;

/// How the points of one spherical shell are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShellLayout {
    Fibonacci,
    Mirrored,
}

/// Points filling a sphere of `radius`; spacing and retraction in absolute length.
pub fn sphere(radius: f64, spacing: f64, retraction: f64, layout: ShellLayout) -> PointSet {
    let outer = radius - retraction;
    let shells = ((outer / spacing + 0.5).floor() as usize).max(1);
    let radii: Vec<f64> = (0..shells).map(|s| outer - s as f64 * spacing).collect();
    let innermost = radii[shells - 1];
    let centre_point = innermost >= spacing;
    let mut offsets = Vec::new();
    let mut volumes = Vec::new();
    let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    for (s, &r) in radii.iter().enumerate() {
        let outside = if s == 0 { radius } else { 0.5 * (radii[s - 1] + r) };
        let inside = if s + 1 < shells {
            0.5 * (r + radii[s + 1])
        } else if centre_point {
            0.5 * r
        } else {
            0.0
        };
        let count = (4.0 * std::f64::consts::PI * r * r / (spacing * spacing)).round() as usize;
        let shell = match layout {
            ShellLayout::Fibonacci => fibonacci_shell(count.max(1)),
            ShellLayout::Mirrored => mirrored_fibonacci_shell(count),
        };
        let share = (ball(outside) - ball(inside)) / shell.len() as f64;
        for point in shell {
            offsets.push([point[0] * r, point[1] * r, point[2] * r]);
            volumes.push(share);
        }
    }
    if centre_point {
        offsets.push([0.0; 3]);
        volumes.push(ball(0.5 * innermost));
    }
    PointSet::new(offsets, volumes)
}

/// `count` nearly uniform unit vectors (golden-angle spiral).
fn fibonacci_shell(count: usize) -> Vec<Vector> {
    let golden_angle = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    (0..count)
        .map(|i| {
            let z = 1.0 - (2 * i + 1) as f64 / count as f64;
            let rho = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden_angle * i as f64;
            [rho * libm::cos(phi), rho * libm::sin(phi), z]
        })
        .collect()
}

/// About `count` nearly uniform unit vectors, symmetric under the mirrors x -> -x, y -> -y and
/// z -> -z of the body frame: a golden-ratio spiral over one quadrant of azimuth at the heights
/// of a Fibonacci lattice of the upper hemisphere, reflected into the other seven octants. Each
/// point keeps half the lattice spacing from the mirror planes, so that it and its image are a
/// spacing apart like any other neighbours. On such a set a field that is axisymmetric about the
/// body's axis (z) carries no sideways force and no torque, so a lone neutral squirmer swims
/// straight, and the fore-aft symmetric B2 mode alone carries no thrust (docs/validation.md,
/// "Particle-fluid coupling").
fn mirrored_fibonacci_shell(count: usize) -> Vec<Vector> {
    let per_octant = (count as f64 / 8.0).round().max(1.0) as usize;
    let spacing = (std::f64::consts::PI / (2 * per_octant) as f64).sqrt();
    let golden_fraction = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut points = Vec::with_capacity(8 * per_octant);
    for i in 0..per_octant {
        let z = 1.0 - (2 * i + 1) as f64 / (2 * per_octant) as f64;
        let rho = (1.0 - z * z).max(0.0).sqrt();
        // The fraction of the quadrant kept clear at each mirror plane: half a spacing.
        let margin = (spacing / (std::f64::consts::PI * rho)).min(0.5);
        let fraction = margin + (1.0 - 2.0 * margin) * ((i as f64 + 0.5) * golden_fraction).fract();
        let phi = std::f64::consts::FRAC_PI_2 * fraction;
        let (x, y) = (rho * libm::cos(phi), rho * libm::sin(phi));
        for height in [z, -z] {
            points.extend([[x, y, height], [-x, y, height], [-x, -y, height], [x, -y, height]]);
        }
    }
    points
}

/// Points filling a prism-like body of `height` along z whose in-plane shape is given by its
/// signed distance at z = 0, within `extent` of the origin: lattice spacing `spacing` in plane,
/// height/3 through the height, at least `retraction` inside. Equal shares of `volume`.
pub fn extruded(
    signed_distance: impl Fn(Vector) -> f64,
    extent: f64,
    height: f64,
    volume: f64,
    spacing: f64,
    retraction: f64,
) -> PointSet {
    let reach = (extent / spacing).ceil() as i64 + 1;
    let mut plane = Vec::new();
    for j in -reach..=reach {
        for i in -reach..=reach {
            let point = [(i as f64 + 0.5) * spacing, (j as f64 + 0.5) * spacing, 0.0];
            if signed_distance(point) <= -retraction {
                plane.push(point);
            }
        }
    }
    let layers = [-height / 3.0, 0.0, height / 3.0];
    let count = plane.len() * layers.len();
    let share = if count > 0 { volume / count as f64 } else { 0.0 };
    let mut offsets = Vec::with_capacity(count);
    for z in layers {
        offsets.extend(plane.iter().map(|p| [p[0], p[1], z]));
    }
    PointSet::new(offsets, vec![share; count])
}
