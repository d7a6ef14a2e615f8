//! Collocation point sets (paper Sec. II B and Fig. 1 inset; Sec. III C for obstacles).
//!
//! A sphere is filled by concentric shells of points about h = `forcing.point_spacing` dx apart
//! (latitude rings about the body axis on each shell), the shells h apart, the outermost
//! retracted from the surface by `forcing.retraction` dx. Each shell owns the spherical slab
//! between the mid-radii to its neighbours (the outermost reaching the surface), shared among
//! its rings by their solid angle and equally inside a ring, so the point volumes sum to the
//! sphere's volume exactly.
//!
//! Rings rather than the Fibonacci lattice of earlier versions: the lattice has no symmetry
//! about the body axis, and a lone neutral squirmer on it at a/dx 5 drifted sideways at 0.6% of
//! U and turned at 0.006 (3% and 0.03 when the constraint was enforced implicitly); on rings it
//! swims straight to round-off when aligned with the grid (docs/validation.md).
//!
//! An obstacle is filled on a lattice of spacing dx in plane and height/3 through the height
//! (the paper), keeping lattice points at least the retraction inside the body; each point gets
//! an equal share of the body's volume.

use super::{PointSet, Vector};

/// Points filling a sphere of `radius`; spacing and retraction in absolute length.
pub fn sphere(radius: f64, spacing: f64, retraction: f64) -> PointSet {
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
        let slab = ball(outside) - ball(inside);
        for (direction, fraction) in ring_shell(r, spacing) {
            offsets.push([direction[0] * r, direction[1] * r, direction[2] * r]);
            volumes.push(slab * fraction);
        }
    }
    if centre_point {
        offsets.push([0.0; 3]);
        volumes.push(ball(0.5 * innermost));
    }
    PointSet::new(offsets, volumes)
}

/// Unit vectors on a shell of radius `r`, about `spacing` apart, with the fraction of the
/// shell's solid angle each owns: latitude rings about the body axis (z), ring i at polar angle
/// (i + 1/2) pi / n, each of an even number (at least 4) of equally spaced points, every other ring turned by half a
/// step. The set is symmetric under z -> -z, x -> -x and y -> -y (even counts) and n-fold about
/// the axis per ring, so an axisymmetric field on it carries no sideways force or torque.
fn ring_shell(r: f64, spacing: f64) -> Vec<(Vector, f64)> {
    let pi = std::f64::consts::PI;
    let rings = ((pi * r / spacing).round() as usize).max(1);
    let mut points = Vec::new();
    for i in 0..rings {
        let (upper, lower) = (i as f64 * pi / rings as f64, (i + 1) as f64 * pi / rings as f64);
        let theta = 0.5 * (upper + lower);
        let band = 0.5 * (libm::cos(upper) - libm::cos(lower));
        let count = 2 * ((pi * r * libm::sin(theta) / spacing).round() as usize).max(2);
        let turn = if i % 2 == 1 { 0.5 } else { 0.0 };
        let (sin_theta, cos_theta) = (libm::sin(theta), libm::cos(theta));
        for j in 0..count {
            let phi = 2.0 * pi * (j as f64 + turn) / count as f64;
            points.push(([sin_theta * libm::cos(phi), sin_theta * libm::sin(phi), cos_theta], band / count as f64));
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
