//! Unit-level checks of the squirmer model (paper Sec. II A-B, Eqs. 2-3) and of the collocation
//! points that carry it (Fig. 1 inset), independent of the flow solver:
//!
//! - the interior active field u_a of Eq. (3) carries no net force and no net torque when summed
//!   over the collocation points (the paper's premise for Eqs. 10-12);
//! - on the surface u_a is the tangential slip of Eq. (2) (radial part zero);
//! - u_a is solenoidal (central finite differences at interior points);
//! - the point volumes sum to the sphere volume, and the points are spaced as requested.

use squirm::particles::collocation::{ShellLayout, sphere};
use squirm::particles::squirmer::SquirmerModel;

type Vector = [f64; 3];

fn model(beta: f64, exponent: i32) -> SquirmerModel {
    SquirmerModel { radius: 1.0, b1: 1.5, b2: beta * 1.5, exponent }
}

fn cross(a: Vector, b: Vector) -> Vector {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn norm(a: Vector) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// An oblique swimming direction, so that no sum is zero merely by lattice symmetry.
fn oblique() -> Vector {
    let e = [0.3, -0.5, 0.8];
    let n = norm(e);
    [e[0] / n, e[1] / n, e[2] / n]
}

/// Net force and torque of u_a over the points of a sphere at a/dx = `resolution`, relative to
/// V B1 and V a B1.
fn net_force_and_torque(resolution: f64, beta: f64, exponent: i32) -> (f64, f64) {
    let dx = 1.0 / resolution;
    let points = sphere(1.0, dx, 0.3 * dx, ShellLayout::Fibonacci);
    let squirmer = model(beta, exponent);
    let e = oblique();
    let mut force = [0.0; 3];
    let mut torque = [0.0; 3];
    for (r, dv) in points.offsets.iter().zip(&points.volumes) {
        let u = squirmer.active_velocity(*r, e);
        let moment = cross(*r, u);
        for a in 0..3 {
            force[a] += u[a] * dv;
            torque[a] += moment[a] * dv;
        }
    }
    let scale = points.volume * squirmer.b1;
    (norm(force) / scale, norm(torque) / scale)
}

#[test]
fn active_field_carries_no_net_force_or_torque() {
    // Eq. (3) integrates to zero exactly over the ball; over the points the sum is a shell
    // quadrature (each shell standing for the slab between mid-radii) of a field that varies
    // like q^m near the surface (and is cut off by the retraction), so a residual force that
    // falls with dx remains. Measured (oblique e, retraction 0.3 dx, any beta: the residual is
    // all in the B1 mode): |F|/(V B1) = 6.4e-3 at a/dx = 8 and 2.2e-3 at 16 for m = 4,
    // 4.5e-3 and 1.4e-3 for m = 2, an order dx^1.5-1.7. We require < 1e-2 at a/dx = 8
    // (1.5x the measured m = 4 value; a wrong sign or a missing factor in Eq. 3 gives O(1)) and
    // a fall of at least 2.5x from a/dx = 8 to 16. The torque vanishes by the axisymmetry of
    // u_a about e up to the irregularity of the Fibonacci shells: measured < 4e-5, required
    // < 1e-3.
    for beta in [-3.0, 0.0, 3.0] {
        for exponent in [2, 4] {
            let (force_8, torque_8) = net_force_and_torque(8.0, beta, exponent);
            let (force_16, torque_16) = net_force_and_torque(16.0, beta, exponent);
            eprintln!(
                "beta {beta:+} m {exponent}: |F|/(V B1) = {force_8:.3e} (a/dx 8), {force_16:.3e} (16); |T|/(V a B1) = {torque_8:.3e}, {torque_16:.3e}"
            );
            assert!(force_8 < 1e-2, "net force {force_8} at a/dx = 8");
            assert!(force_16 < 0.4 * force_8, "net force does not fall: {force_8} -> {force_16}");
            assert!(torque_8 < 1e-3 && torque_16 < 1e-3, "net torque {torque_8}, {torque_16}");
        }
    }
}

#[test]
fn active_field_on_the_surface_is_the_slip_of_eq_2() {
    // An independent construction of e_r, e_theta from spherical angles about e = z, rotated
    // to an oblique e; on r = a, Eq. (3) must give u_r = 0 and u_theta = B1 sin + B2 sin cos.
    // Both are evaluated in floating point from the same formula, so 1e-12 relative.
    for beta in [-3.0, 0.0, 3.0, 5.0] {
        for exponent in [1, 2, 4, 6] {
            let squirmer = model(beta, exponent);
            for i in 0..24 {
                let theta = std::f64::consts::PI * (i as f64 + 0.5) / 24.0;
                let phi = 0.7 + 0.3 * i as f64;
                let (s, c) = theta.sin_cos();
                let e_r = [s * phi.cos(), s * phi.sin(), c];
                let e_theta = [c * phi.cos(), c * phi.sin(), -s];
                let u = squirmer.active_velocity(e_r, [0.0, 0.0, 1.0]);
                let radial = u[0] * e_r[0] + u[1] * e_r[1] + u[2] * e_r[2];
                let polar = u[0] * e_theta[0] + u[1] * e_theta[1] + u[2] * e_theta[2];
                let slip = squirmer.surface_slip(c, s);
                assert!((slip - (1.5 * s + beta * 1.5 * s * c)).abs() < 1e-12);
                assert!(radial.abs() < 1e-12, "u_r = {radial} on the surface (beta {beta}, m {exponent})");
                assert!((polar - slip).abs() < 1e-12, "u_theta = {polar}, slip {slip}");
                let azimuthal = u[0] * (-phi.sin()) + u[1] * phi.cos();
                assert!(azimuthal.abs() < 1e-12, "swirl {azimuthal}");
            }
        }
    }
}

#[test]
fn active_field_is_divergence_free() {
    // Central differences with h = 1e-4: the truncation error is h^2/6 |u'''| ~ 1e-7 B1/a
    // (|u'''| ~ m^3 B1/a^3); round-off ~ 1e-16/h ~ 1e-12. A non-solenoidal Eq. (3) (a wrong
    // radial factor) gives |div u_a| ~ B1/a. Tolerance 1e-5 B1/a.
    let h = 1e-4;
    let e = oblique();
    for beta in [-3.0, 0.0, 3.0] {
        for exponent in [2, 4] {
            let squirmer = model(beta, exponent);
            let mut worst: f64 = 0.0;
            for i in 0..200 {
                // Points spread through 0.1 < r < 0.95 in all directions.
                let t = (i as f64 + 0.5) / 200.0;
                let r = 0.1 + 0.85 * t;
                let z = 1.0 - 2.0 * t;
                let rho = (1.0 - z * z).sqrt();
                let phi = 2.399963 * i as f64;
                let x = [r * rho * phi.cos(), r * rho * phi.sin(), r * z];
                let mut divergence = 0.0;
                for axis in 0..3 {
                    let mut plus = x;
                    let mut minus = x;
                    plus[axis] += h;
                    minus[axis] -= h;
                    let up = squirmer.active_velocity(plus, e)[axis];
                    let down = squirmer.active_velocity(minus, e)[axis];
                    divergence += (up - down) / (2.0 * h);
                }
                worst = worst.max(divergence.abs() / squirmer.b1);
            }
            eprintln!("beta {beta:+} m {exponent}: max |div u_a| a/B1 = {worst:.2e}");
            assert!(worst < 1e-5, "div u_a = {worst} B1/a");
        }
    }
}

#[test]
fn collocation_volumes_sum_to_the_sphere_and_spacing_is_as_requested() {
    let sphere_volume = 4.0 / 3.0 * std::f64::consts::PI;
    for (layout, resolution, (spacing_ratio, retraction_ratio)) in [ShellLayout::Fibonacci, ShellLayout::Mirrored]
        .into_iter()
        .flat_map(|layout| [4.0, 8.0, 16.0].map(|resolution| (layout, resolution)))
        .flat_map(|(layout, resolution)| {
            [(1.0, 0.3), (1.0, 0.2), (1.2, 0.5), (1.5, 0.44)].map(|pair| (layout, resolution, pair))
        })
    {
        {
            let dx = 1.0 / resolution;
            let spacing = spacing_ratio * dx;
            let points = sphere(1.0, spacing, retraction_ratio * dx, layout);
            let total: f64 = points.volumes.iter().sum();
            // Shell slabs telescope: exact up to round-off.
            assert!((total - sphere_volume).abs() < 1e-12 * sphere_volume, "volume {total}");
            assert!((points.volume - sphere_volume).abs() < 1e-12 * sphere_volume);
            assert!(points.volumes.iter().all(|v| *v > 0.0));
            // Every point inside, the outermost at the retraction up to the shift that puts the
            // points' centroid on the body centre (at most 0.002 dx, measured at a/dx 4).
            let outer = points.offsets.iter().map(|r| norm(*r)).fold(0.0, f64::max);
            assert!((outer - (1.0 - retraction_ratio * dx)).abs() < 0.01 * dx, "outermost radius {outer}");
            let mut centroid = [0.0; 3];
            for (r, v) in points.offsets.iter().zip(&points.volumes) {
                for axis in 0..3 {
                    centroid[axis] += r[axis] * v;
                }
            }
            assert!(norm(centroid) < 1e-14, "sum r dV = {centroid:?}");
            // Volume per point (V/N)^(1/3) is the mean spacing of a uniform 3-D filling; shells a
            // spacing apart with one point per spacing^2 of area make it the spacing itself,
            // up to the rounding of the shell count and of the points per shell (measured
            // 0.93-0.98 at a/dx = 4, 0.97-0.99 at 8, 0.98-0.99 at 16): within 8% required.
            // The mean nearest-neighbour distance (on a shell or to the next shell) measures
            // 0.94-0.96 spacings at every resolution; we require 0.85-1.25 (a spacing in the
            // wrong unit, or shells twice as dense, falls outside).
            let per_point = (sphere_volume / points.offsets.len() as f64).cbrt() / spacing;
            let nearest = mean_nearest_neighbour(&points.offsets) / spacing;
            eprintln!(
                "{layout:?} a/dx {resolution} h/dx {spacing_ratio} retraction {retraction_ratio}: {} points, (V/N)^(1/3)/h = {per_point:.3}, nearest/h = {nearest:.3}",
                points.offsets.len()
            );
            assert!((per_point - 1.0).abs() < 0.08, "volume per point {per_point} h^3");
            let closest = match layout {
                ShellLayout::Fibonacci => 0.85,
                // A point and its mirror images sit closer than lattice neighbours where the
                // spiral comes near a mirror plane (measured 0.67-0.90 h).
                ShellLayout::Mirrored => 0.65,
            };
            assert!((closest..1.25).contains(&nearest), "mean nearest-neighbour distance {nearest} h");
        }
    }
}

fn mean_nearest_neighbour(points: &[Vector]) -> f64 {
    let mut total = 0.0;
    for (i, p) in points.iter().enumerate() {
        let mut best = f64::INFINITY;
        for (j, q) in points.iter().enumerate() {
            if i != j {
                best = best.min(norm([p[0] - q[0], p[1] - q[1], p[2] - q[2]]));
            }
        }
        total += best;
    }
    total / points.len() as f64
}

#[test]
fn mirrored_shells_are_symmetric_under_the_three_mirrors() {
    // The implicit scheme's layout: every point's images under x -> -x, y -> -y and z -> -z are
    // points of the set (up to the centroid shift, which is zero by that symmetry), with the
    // same volume. This is what makes a lone neutral squirmer swim straight and keeps the
    // fore-aft symmetric B2 mode from carrying thrust; the Fibonacci layout fails it.
    for resolution in [5.0, 8.0] {
        let dx = 1.0 / resolution;
        for (layout, symmetric) in [(ShellLayout::Mirrored, true), (ShellLayout::Fibonacci, false)] {
            let points = sphere(1.0, 1.5 * dx, 0.44 * dx, layout);
            let has = |target: Vector| points.offsets.iter().any(|r| (0..3).all(|a| (r[a] - target[a]).abs() < 1e-12));
            let all_mirrored = points
                .offsets
                .iter()
                .all(|r| has([-r[0], r[1], r[2]]) && has([r[0], -r[1], r[2]]) && has([r[0], r[1], -r[2]]));
            assert_eq!(all_mirrored, symmetric, "{layout:?} at a/dx {resolution}");
        }
    }
}
