//! Each replay statistic on constructed data with a known answer.

use squirm::geometry::BodyShape;
use squirm::geometry::PeriodicBox;
use squirm::geometry::quaternion_about_z;
use squirm::replay::g_r::{self, DistanceBins};
use squirm::replay::{c_uu, msd, p_theta, q6};
use squirm::simulation::records::ObstaclesRecord;
use std::f64::consts::PI;

mod replay_support;
use replay_support::*;

fn planar_box(length: [f64; 2]) -> PeriodicBox {
    PeriodicBox { length: [length[0], length[1], 10.0], periodic: [true, true, false] }
}

fn lattice_frame(points: &[[f64; 3]]) -> squirm::simulation::records::ParticlesRecord {
    particles_frame(0, 0.0, points.iter().enumerate().map(|(id, p)| particle(id as u32, *p, [0.0; 3])).collect())
}

/// On a perfect hexagonal lattice of bond length s = 2 the only distances below 4.1 are s,
/// sqrt(3) s and 2 s, so g(r) is zero except in the three rings holding them (ring width 0.07
/// keeps every one of those distances away from a ring edge), and the first ring holds the six
/// nearest neighbours: rho_0 g S(r) (N - 1) / N = 6 up to rounding.
#[test]
fn pair_distribution_of_a_hexagonal_lattice_peaks_at_one_root_three_and_two_spacings() {
    let spacing = 2.0;
    let (points, length) = hexagonal_lattice(12, 14, spacing, 5.0);
    let periodic = planar_box(length);
    let bins = DistanceBins { width: 0.07, max_distance: 0.5 * length[0].min(length[1]), planar: true };
    let distribution = g_r::compute(&[lattice_frame(&points)], &periodic, &bins);
    let expected: Vec<usize> =
        [spacing, 3.0_f64.sqrt() * spacing, 2.0 * spacing].iter().map(|r| (r / 0.07) as usize).collect();
    for (index, (r, g)) in distribution.r.iter().zip(&distribution.g).enumerate() {
        if *r > 4.1 {
            break;
        }
        if expected.contains(&index) {
            assert!(*g > 1.0, "peak at ring {index} (r = {r}) has g = {g}");
        } else {
            assert_eq!(*g, 0.0, "ring {index} (r = {r})");
        }
    }
    let density = points.len() as f64 / (length[0] * length[1]);
    let ring = PI * ((expected[0] + 1) as f64 * 0.07).powi(2) - PI * (expected[0] as f64 * 0.07).powi(2);
    let neighbours = density * distribution.g[expected[0]] * ring * (points.len() as f64 - 1.0) / points.len() as f64;
    assert!((neighbours - 6.0).abs() < 1e-9, "first shell holds {neighbours}");
}

/// Every site of a perfect hexagonal lattice has its six neighbours at multiples of 60 degrees:
/// |q6|^2 = 1 to rounding (1e-12).
#[test]
fn bond_order_of_a_hexagonal_lattice_is_one() {
    let (points, length) = hexagonal_lattice(10, 12, 2.0, 5.0);
    let periodic = planar_box(length);
    let values = q6::frame_bond_order(&points, &periodic);
    assert_eq!(values.len(), points.len());
    for value in values {
        assert!((value - 1.0).abs() < 1e-12, "|q6|^2 = {value}");
    }
    let order = q6::compute(&[lattice_frame(&points)], &periodic);
    assert!((order.mean - 1.0).abs() < 1e-12);
    assert_eq!(*order.distribution.counts.last().unwrap(), points.len() as u64);
}

fn obstacle_path(times: &[f64], positions: &[[f64; 3]]) -> Vec<ObstaclesRecord> {
    times
        .iter()
        .zip(positions)
        .enumerate()
        .map(|(step, (time, position))| {
            obstacles_frame(
                step as u64,
                *time,
                vec![obstacle(0, "cylinder", *position, [1.0, 0.0, 0.0, 0.0], [0.0; 3])],
            )
        })
        .collect()
}

/// A straight path at speed v, wrapped into a 10 x 10 periodic box on the way: after unwrapping,
/// MSD(tau) = v^2 tau^2 and the local slope is 2 (to rounding, 1e-9 relative).
#[test]
fn msd_of_a_straight_path_across_periodic_boundaries_is_ballistic() {
    let periodic = planar_box([10.0, 10.0]);
    let velocity = [0.7, -0.4];
    let times: Vec<f64> = (0..300).map(|k| 0.5 * k as f64).collect();
    let wrapped: Vec<[f64; 3]> = times
        .iter()
        .map(|t| [(1.0 + velocity[0] * t).rem_euclid(10.0), (9.0 + velocity[1] * t).rem_euclid(10.0), 5.0])
        .collect();
    let unwrapped = periodic.unwrap(&wrapped);
    for (t, p) in times.iter().zip(&unwrapped) {
        assert!((p[0] - (1.0 + velocity[0] * t)).abs() < 1e-9 && (p[1] - (9.0 + velocity[1] * t)).abs() < 1e-9);
    }
    let curves = msd::compute(&obstacle_path(&times, &wrapped), &periodic, true);
    let speed_squared = velocity[0] * velocity[0] + velocity[1] * velocity[1];
    assert_eq!(curves.len(), 1);
    for point in &curves[0].points {
        let expected = speed_squared * point.lag_time * point.lag_time;
        assert!((point.msd - expected).abs() < 1e-9 * expected, "{point:?}");
        assert!((point.local_slope - 2.0).abs() < 1e-9, "{point:?}");
    }
}

/// A seeded Gaussian random walk in the plane with D = 0.5 per unit time, 50 000 steps: MSD(tau)
/// = 4 D tau. With about 50 000 / lag independent windows the relative error at lag 10 is
/// about 1.5 %; 8 % leaves a wide margin for this fixed seed. The local slope is 1 within 0.15.
#[test]
fn msd_of_a_seeded_random_walk_is_four_d_tau() {
    let mut random = SplitMix64(2019);
    let (diffusivity, dt): (f64, f64) = (0.5, 1.0);
    let step = (2.0 * diffusivity * dt).sqrt();
    let mut position = [0.0, 0.0, 0.0];
    let mut path = Vec::new();
    let mut times = Vec::new();
    for k in 0..50_000 {
        path.push(position);
        times.push(k as f64 * dt);
        position[0] += step * random.normal();
        position[1] += step * random.normal();
    }
    let points = msd::mean_square_displacement(&times, &path, true);
    for point in points.iter().take(10) {
        let expected = 4.0 * diffusivity * point.lag_time;
        assert!((point.msd - expected).abs() < 0.08 * expected, "{point:?}");
        assert!((point.local_slope - 1.0).abs() < 0.15, "{point:?}");
    }
}

/// u = cos(k x), v = 0 on a periodic 32 x 32 plane: the autocorrelation along x is cos(k r)
/// exactly (the FFT is exact for a resolved mode; 1e-10), C_uu(0) = 1, and the ring average is
/// the angular mean of cos(k r cos phi) = J0(k r), within 0.12 from averaging over rings one
/// sample wide.
#[test]
fn velocity_correlation_of_a_single_fourier_mode_is_its_cosine() {
    let size = [32, 32];
    let spacing = 0.5;
    let length = spacing * size[0] as f64;
    let wavenumber = 2.0 * PI * 2.0 / length;
    let mut u = Vec::new();
    for _ in 0..size[1] {
        for i in 0..size[0] {
            u.push((wavenumber * spacing * (i as f64 + 0.5)).cos());
        }
    }
    let zeros = vec![0.0; u.len()];
    let records: Vec<_> = (0..3).map(|k| plane(k, k as f64, size, spacing, &u, &zeros, &zeros)).collect();
    let correlation = c_uu::compute(&records).unwrap();
    assert!((correlation.radial[0] - 1.0).abs() < 1e-12);
    for (k, r) in correlation.r.iter().enumerate() {
        assert!((correlation.along_x[k] - (wavenumber * r).cos()).abs() < 1e-10, "r = {r}");
        if k > 0 && k <= 8 {
            let bessel = libm::j0(wavenumber * r);
            assert!((correlation.radial[k] - bessel).abs() < 0.12, "r = {r}: {} vs J0 {bessel}", correlation.radial[k]);
        }
    }
}

/// C_uu is over the real fluid only (Eq. 30 with the paper's Fig. 5 rule): the same single mode
/// with a band of rows inside a body, where the (fictitious) fluid moves at 100, gives the same
/// cos(k r) along x, since each fluid row alone averages to it (1e-10).
#[test]
fn velocity_correlation_leaves_out_the_fluid_inside_bodies() {
    let size = [32, 32];
    let spacing = 0.5;
    let wavenumber = 2.0 * PI * 2.0 / (spacing * size[0] as f64);
    let (mut u, mut solid) = (Vec::new(), Vec::new());
    for j in 0..size[1] {
        for i in 0..size[0] {
            let inside = (10..16).contains(&j);
            u.push(if inside { 100.0 } else { (wavenumber * spacing * (i as f64 + 0.5)).cos() });
            solid.push(if inside { 1.0 } else { 0.0 });
        }
    }
    let zeros = vec![0.0; u.len()];
    let records: Vec<_> = (0..2).map(|k| plane(k, k as f64, size, spacing, &u, &zeros, &solid)).collect();
    let correlation = c_uu::compute(&records).unwrap();
    for (k, r) in correlation.r.iter().enumerate() {
        assert!((correlation.along_x[k] - (wavenumber * r).cos()).abs() < 1e-10, "r = {r}: {}", correlation.along_x[k]);
    }
}

/// An obstacle turned by 30 degrees moving and pushed along 100 degrees in the lab has all of U,
/// F_H and F_C at 70 degrees in its body frame: the whole probability sits in bin 7 (70-80
/// degrees), p Δθ = 1 there and 0 elsewhere.
#[test]
fn direction_distribution_of_a_constant_direction_fills_one_bin() {
    let turn = quaternion_about_z(30.0_f64.to_radians());
    let direction = 100.0_f64.to_radians();
    let lab = [direction.cos(), direction.sin(), 0.0];
    let frames: Vec<ObstaclesRecord> = (0..50)
        .map(|step| {
            let mut record = obstacle(0, "cylinder", [5.0, 5.0, 5.0], turn, lab);
            record.force_hydro = [2.0 * lab[0], 2.0 * lab[1], 0.0];
            record.force_collision = [0.1 * lab[0], 0.1 * lab[1], 0.0];
            obstacles_frame(step, step as f64, vec![record])
        })
        .collect();
    let shape = BodyShape::Cylinder { radius: 3.0, height: 2.0 };
    let periodic = planar_box([20.0, 20.0]);
    let result = p_theta::compute(&frames, &[], 0, &shape, &periodic, 1.0, 1.0);
    for histogram in [&result.velocity, &result.force_hydro, &result.force_collision] {
        let density = histogram.density();
        for (bin, p) in density.iter().enumerate() {
            let expected = if bin == 7 { 1.0 } else { 0.0 };
            assert!((p * histogram.width() - expected).abs() < 1e-12, "bin {bin}: {p}");
        }
    }
    assert_eq!(result.force_surface.total, 0, "no squirmers, no surface force");
}

fn lattice_around(half: f64, spacing: f64) -> Vec<[f64; 3]> {
    let count = (2.0 * half / spacing) as i64;
    let mut points = Vec::new();
    for j in 0..count {
        for i in 0..count {
            points.push([-half + (i as f64 + 0.5) * spacing, -half + (j as f64 + 0.31) * spacing, 0.0]);
        }
    }
    points
}

/// Eq. (33) with a uniform density: F_S vanishes. For the cylinder (symmetric about its centre,
/// and the lattice symmetric in x) the x sum cancels to rounding and the y sum to a lattice
/// error; for the wedge, which is not symmetric, the integral still vanishes in the continuum
/// (normals of each closed level set sum to zero) and the lattice sum is below 1 % of the count.
/// Squirmers piled in the wedge's inner cusp push it towards its apex, body -x.
#[test]
fn surface_force_of_a_uniform_density_vanishes() {
    let cylinder = BodyShape::Cylinder { radius: 3.0, height: 2.0 };
    let points = lattice_around(8.0, 0.05);
    let counted = points.iter().filter(|p| cylinder.signed_distance(**p) < 2.0).count() as f64;
    let force = p_theta::surface_force(&cylinder, &points, 1.0, 1.0);
    assert!(force[0].abs() < 1e-9 * counted && force[1].abs() < 1e-2 * counted, "{force:?} of {counted}");

    let wedge = BodyShape::Wedge { arm_length: 6.0, thickness: 1.0, opening_angle_radians: PI / 3.0, height: 2.0 };
    let points = lattice_around(9.0, 0.03);
    let counted = points.iter().filter(|p| wedge.signed_distance(**p) < 2.0).count() as f64;
    let force = p_theta::surface_force(&wedge, &points, 1.0, 1.0);
    assert!((force[0] * force[0] + force[1] * force[1]).sqrt() < 1e-2 * counted, "{force:?} of {counted}");

    let apex_x = wedge.in_plane_outline(0).iter().map(|v| v[0]).fold(f64::INFINITY, f64::min);
    let pile = [[apex_x + 3.0, 0.05, 0.0], [apex_x + 3.0, -0.05, 0.0]];
    let force = p_theta::surface_force(&wedge, &pile, 1.0, 1.0);
    assert!(force[0] < -0.9 && force[1].abs() < 1e-12, "cusp push {force:?}");
}
