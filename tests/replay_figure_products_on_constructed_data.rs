//! The replay products the paper's figures need beyond the contract's statistics (issue 15),
//! each on constructed data whose answer is known by hand: the trajectory plot (every body, the
//! plane of motion, the obstacle's outline at its start and end pose, the thinning of long
//! logs), `monolayer_flow` (Fig. 4a-c, e-g), `comoving_flow` (Fig. 1b-d), `vertical_flow` and
//! `speed_decay` (Fig. 4d, h and inset) and `migration` (Fig. 11b inset), through their modules
//! and through `replay::replay` / `replay::compare`, reading the CSV files back.
//!
//! Checked against hand mutations of src/replay (each reverted; each made the named test fail):
//! - trajectory.rs: the end pose drawn with the start quaternion:
//!   `trajectory_draws_every_body_and_the_obstacle_at_both_poses`;
//! - trajectory.rs: x-y always (`if true { return [0, 1] }`): `trajectory_is_drawn_in_the_plane_of_motion`;
//! - trajectory.rs: the last frame not kept: `long_trajectories_are_thinned_to_the_row_budget`;
//! - comoving_flow.rs: U not subtracted from u, or the plain difference instead of the minimum
//!   image: `comoving_flow_subtracts_the_swimmer_velocity_on_its_axis_plane`;
//! - vertical_flow.rs: solid samples counted: `speed_decay_is_the_mean_fluid_speed_at_each_distance`;
//! - migration.rs: |u| instead of |(u, v)|: `migration_of_a_gliding_wedge_is_ballistic_at_its_speed`;
//! - monolayer_flow.rs (now fields.rs `PlaneView::arrows`): (v, u) instead of (u, v):
//!   `monolayer_flow_draws_the_lattice_at_q6_one_and_the_plane_velocity`.

use squirm::geometry::{Axis, BodyShape, PeriodicBox, quaternion_about_z};
use squirm::replay::plot::Figure;
use squirm::replay::scene::{Item, Paint};
use squirm::replay::{self, ReplayInput, StatName, TimeWindow, comoving_flow, migration, trajectory, vertical_flow};
use squirm::simulation::records::{FieldPlaneRecord, ParticlesRecord};

mod replay_support;
use replay_support::*;

fn periodic_box(length: [f64; 3]) -> PeriodicBox {
    PeriodicBox { length, periodic: [true, true, true] }
}

/// A plane record normal to `normal` at `coordinate`, with the velocity of each sample given
/// by `velocity(first in-plane coordinate, second)` and no solid.
fn plane_record(
    step: u64,
    time: f64,
    normal: Axis,
    coordinate: f64,
    size: [usize; 2],
    spacing: f64,
    velocity: impl Fn(f64, f64) -> [f64; 3],
) -> FieldPlaneRecord {
    let [a, b] = normal.in_plane();
    let mut origin = [0.0; 3];
    origin[a] = 0.5 * spacing;
    origin[b] = 0.5 * spacing;
    origin[normal.index()] = coordinate;
    let (mut u, mut v, mut w) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..size[1] {
        for i in 0..size[0] {
            let value = velocity(origin[a] + spacing * i as f64, origin[b] + spacing * j as f64);
            u.push(value[0]);
            v.push(value[1]);
            w.push(value[2]);
        }
    }
    let count = size[0] * size[1];
    FieldPlaneRecord {
        step,
        time,
        name: format!("plane_{normal}"),
        normal,
        coordinate,
        size: [size[0] as u32, size[1] as u32],
        origin,
        spacing,
        u,
        v,
        w,
        p: vec![0.0; count],
        solid: vec![0.0; count],
    }
}

/// Fifteen squirmers (more than the legend holds, more than the ten the table used to keep)
/// and a wedge turned by 90 degrees between the first and the last of three frames: sixteen
/// tracks, every squirmer drawn on the colour bar at its id, the wedge's outline at the start
/// pose (dashed) and at the end pose (solid) exactly its cross section rotated and moved there.
#[test]
fn trajectory_draws_every_body_and_the_obstacle_at_both_poses() {
    let shape = BodyShape::Wedge { arm_length: 6.0, thickness: 1.0, opening_angle_radians: 1.0, height: 2.0 };
    let frames: Vec<ParticlesRecord> = (0..3)
        .map(|f| {
            let squirmers = (0..15).map(|k| particle(k, [1.0 + 2.0 * k as f64, 0.5 * f as f64 + 3.0, 4.0], [0.0; 3]));
            particles_frame(f, f as f64, squirmers.collect())
        })
        .collect();
    let centres = [[10.0, 10.0, 4.0], [11.0, 10.0, 4.0], [12.0, 11.0, 4.0]];
    let obstacles: Vec<_> = (0..3)
        .map(|f| {
            let angle = 0.25 * std::f64::consts::PI * f as f64;
            obstacles_frame(
                f as u64,
                f as f64,
                vec![obstacle(0, "wedge", centres[f], quaternion_about_z(angle), [0.0; 3])],
            )
        })
        .collect();
    let result = trajectory::compute(&frames, &obstacles, &[Some(shape)], &periodic_box([32.0, 32.0, 8.0]), true);
    assert_eq!(result.tracks.len(), 16);
    assert_eq!(result.axes, [0, 1]);
    let output = trajectory::output(&result);
    assert_eq!(output.table.rows.len(), 16 * 3);
    let Figure::Scenes(scenes) = &output.figure else { panic!("a scene") };
    let scene = &scenes[0];
    let bar = scene.colour_bar.as_ref().expect("a colour bar for 15 squirmers");
    assert_eq!((bar.low, bar.high), (0.0, 14.0));
    let mut path_values: Vec<f64> = scene
        .items
        .iter()
        .filter_map(|p| match (&p.item, p.paint) {
            (Item::Path(_), Paint::Scale(value)) => Some(value),
            _ => None,
        })
        .collect();
    path_values.sort_by(f64::total_cmp);
    assert_eq!(path_values, (0..15).map(f64::from).collect::<Vec<_>>(), "one path per squirmer, by id");
    let outlines: Vec<(&Vec<[f64; 2]>, bool)> = scene
        .items
        .iter()
        .filter_map(|p| match (&p.item, p.paint) {
            (Item::Outline { vertices, dashed }, Paint::Black) if vertices.len() != 4 => Some((vertices, *dashed)),
            _ => None,
        })
        .collect();
    assert_eq!(outlines.len(), 2, "start and end pose");
    let body = shape.in_plane_outline(96);
    for ((vertices, dashed), (centre, angle, expect_dashed)) in
        outlines.iter().zip([(centres[0], 0.0, true), (centres[2], std::f64::consts::FRAC_PI_2, false)])
    {
        assert_eq!(*dashed, expect_dashed);
        for (drawn, v) in vertices.iter().zip(&body) {
            let (c, s) = (angle.cos(), angle.sin());
            close(drawn[0], centre[0] + c * v[0] - s * v[1], "outline x");
            close(drawn[1], centre[1] + s * v[0] + c * v[1], "outline y");
        }
    }
}

/// A side-by-side pair swimming along z that parts along y (x fixed): drawn in the y-z plane;
/// the same paths confined to a monolayer are drawn in x-y.
#[test]
fn trajectory_is_drawn_in_the_plane_of_motion() {
    let frames: Vec<ParticlesRecord> = (0..10)
        .map(|f| {
            let (t, spread) = (f as f64, 0.1 * f as f64);
            particles_frame(
                f,
                t,
                vec![
                    particle(0, [6.0, 5.0 - spread, 3.0 + 0.4 * t], [0.0; 3]),
                    particle(1, [6.0, 7.5 + spread, 3.0 + 0.4 * t], [0.0; 3]),
                ],
            )
        })
        .collect();
    let periodic = periodic_box([12.8, 12.8, 12.8]);
    assert_eq!(trajectory::compute(&frames, &[], &[], &periodic, false).axes, [1, 2]);
    assert_eq!(trajectory::compute(&frames, &[], &[], &periodic, true).axes, [0, 1]);
    let Figure::Scenes(scenes) = trajectory::output(&trajectory::compute(&frames, &[], &[], &periodic, false)).figure
    else {
        panic!("a scene")
    };
    assert_eq!((scenes[0].x_label.as_str(), scenes[0].y_label.as_str()), ("y / a", "z / a"));
    assert!(scenes[0].colour_bar.is_none(), "two squirmers get a legend");
    assert!(scenes[0].legend.iter().any(|(text, _)| text == "squirmer 1"));
}

/// A log longer than the row budget keeps every k-th frame and the last, at most the budget.
#[test]
fn long_trajectories_are_thinned_to_the_row_budget() {
    let frames = 250_001;
    let bodies = 8;
    let kept = trajectory::kept_frames(frames, bodies);
    assert!(kept.len() * bodies <= trajectory::ROW_BUDGET + bodies, "{} rows", kept.len() * bodies);
    assert_eq!(kept[0], 0);
    assert_eq!(kept[1], 3, "stride ceil(250001 * 8 / 1e6) = 3");
    assert_eq!(*kept.last().unwrap(), frames - 1);
    assert_eq!(trajectory::kept_frames(100, 8), (0..100).collect::<Vec<_>>());
}

/// Squirmers on a perfect hexagonal lattice all have |q6|^2 = 1; the arrows are the plane's
/// (u, v) = (y, -x) at the sampled points, every 2nd sample of an 80 x 80 plane.
#[test]
fn monolayer_flow_draws_the_lattice_at_q6_one_and_the_plane_velocity() {
    let (lattice, [lx, ly]) = hexagonal_lattice(6, 6, 2.5, 4.0);
    let mut input = ReplayInput { config: monolayer_config([lx, ly, 8.0]), ..Default::default() };
    input.particles.push(particles_frame(
        0,
        0.0,
        lattice.iter().enumerate().map(|(k, p)| particle(k as u32, *p, [0.0; 3])).collect(),
    ));
    let spacing = lx / 80.0;
    let mut record = plane_record(0, 0.0, Axis::Z, 4.0, [80, 80], spacing, |x, y| [y, -x, 0.0]);
    record.name = "mid_z".into();
    input.fields.insert("mid_z".into(), vec![record]);
    let out = Scratch::new("monolayer");
    replay::replay(&input, &out.0, &[StatName::MonolayerFlow], TimeWindow::default(), &mut |_, _| {}).unwrap();
    let (header, rows) = read_csv(&out.0.join("monolayer_flow.csv"));
    let (kind, x, y, u, v, q6) = (
        column(&header, "kind"),
        column(&header, "x"),
        column(&header, "y"),
        column(&header, "u"),
        column(&header, "v"),
        column(&header, "q6_squared"),
    );
    let squirmers: Vec<&Vec<String>> = rows.iter().filter(|r| r[kind] == "squirmer").collect();
    assert_eq!(squirmers.len(), 36);
    for row in &squirmers {
        close(value(&row[q6]), 1.0, "|q6|^2 on the lattice");
    }
    let arrows: Vec<&Vec<String>> = rows.iter().filter(|r| r[kind] == "flow").collect();
    assert_eq!(arrows.len(), 40 * 40);
    for row in arrows {
        close(value(&row[u]), value(&row[y]), "u = y");
        close(value(&row[v]), -value(&row[x]), "v = -x");
    }
    assert!(out.0.join("monolayer_flow.png").exists());
}

/// A swimmer along z at (0.3, 4, 4) in a periodic box of 8, moving at U = (0.1, 0, 1), on the
/// plane y = 4 where the lab velocity is U + (0.5 r_x, 0, -0.25 r_z) with r the minimum-image
/// offset from the swimmer: in its frame u - U = (0.5 r_x, -0.25 r_z) at every sample, also
/// those across the periodic side x = 0. A plane off the centre by more than a spacing, or a
/// swimmer pointing out of the plane, is not used.
#[test]
fn comoving_flow_subtracts_the_swimmer_velocity_on_its_axis_plane() {
    let periodic = periodic_box([8.0, 8.0, 8.0]);
    let centre = [0.3, 4.0, 4.0];
    let velocity = [0.1, 0.0, 1.0];
    let offset = |x: f64, z: f64| periodic.separation(centre, [x, 4.0, z]);
    let lab = |x: f64, z: f64| {
        let r = offset(x, z);
        [velocity[0] + 0.5 * r[0], 0.0, velocity[2] - 0.25 * r[2]]
    };
    let mut swimmer = particle(0, centre, velocity);
    swimmer.orientation = [0.0, 0.0, 1.0];
    let particles = vec![particles_frame(10, 0.1, vec![swimmer.clone()])];
    let through = plane_record(10, 0.1, Axis::Y, 4.05, [64, 64], 0.125, lab);
    let off_centre = plane_record(10, 0.1, Axis::Y, 4.2, [64, 64], 0.125, lab);
    let planes = [("off", std::slice::from_ref(&off_centre))];
    assert!(comoving_flow::find(&planes, &particles).is_none(), "0.2 off the centre, spacing 0.125");
    let mut across = particles.clone();
    across[0].particles[0].orientation = [0.0, 1.0, 0.0];
    let planes = [("y", std::slice::from_ref(&through))];
    assert!(comoving_flow::find(&planes, &across).is_none(), "e along the normal");
    let (record, found) = comoving_flow::find(&planes, &particles).expect("the axis plane");
    let flow = comoving_flow::compute(record, found, &periodic, 1.0).unwrap();
    assert_eq!(flow.side, 64, "half width 5 a cut to half the plane, 4, at spacing 0.125");
    let mut across_boundary = 0;
    for (r, relative) in flow.offsets.iter().zip(&flow.relative) {
        assert!(relative[0].is_finite(), "every cell of the square has a sample");
        close(relative[0], 0.5 * r[0], "u - U along x");
        close(relative[1], -0.25 * r[1], "w - W along z");
        if r[0] < -0.3 {
            across_boundary += 1;
        }
    }
    assert!(across_boundary > 1000, "samples beyond x = 0: {across_boundary}");
}

/// A vertical plane y = 4 of a monolayer at z = 4 where |u| = w = exp(-|z - 4|) and one solid
/// sample: the decay is exp(-d) at the mean distance d of each bin (each bin holds two rows of
/// samples at the same distance), the solid sample left out of its bin's count.
#[test]
fn speed_decay_is_the_mean_fluid_speed_at_each_distance() {
    let spacing = 0.25;
    let mut record =
        plane_record(0, 0.0, Axis::Y, 4.0, [32, 32], spacing, |_, z| [0.0, 0.0, (-(z - 4.0_f64).abs()).exp()]);
    record.solid[5 + 32 * 16] = 1.0;
    let decay = vertical_flow::decay(&[record.clone(), record], 4.0).unwrap();
    assert_eq!(decay.distance.len(), 16);
    for (k, (distance, speed)) in decay.distance.iter().zip(&decay.mean_speed).enumerate() {
        close(*distance, spacing * (k as f64 + 0.5), "bin distance");
        close(*speed, (-distance).exp(), "mean |u|");
    }
    assert_eq!(decay.samples[0], 2 * 64 - 2, "two records of two rows of 32, less the solid sample twice");
    assert_eq!(decay.samples[1], 2 * 64);
}

/// A wedge gliding at constant velocity (0.3, 0.4) for 50 frames: mean speed 0.5 and MSD
/// = 0.25 tau^2, slope 2; its opening angle comes from run.toml. Two runs of 60 and 90 degrees
/// compared give one table with both.
#[test]
fn migration_of_a_gliding_wedge_is_ballistic_at_its_speed() {
    let run = |angle: f64, speed_factor: f64| {
        let mut config = monolayer_config([32.0, 32.0, 8.0]);
        let mut wedge = wedge_config([16.0, 16.0, 4.0]);
        if let squirm::config::ObstacleShape::Wedge(size) = &mut wedge.shape {
            size.opening_angle = angle;
        }
        config.obstacles.push(wedge);
        let mut input = ReplayInput { config, ..Default::default() };
        for f in 0..50 {
            let t = 0.1 * f as f64;
            let (vx, vy) = (0.3 * speed_factor, 0.4 * speed_factor);
            let position = [(16.0 + vx * t).rem_euclid(32.0), (16.0 + vy * t).rem_euclid(32.0), 4.0];
            input.obstacles.push(obstacles_frame(
                f,
                t,
                vec![obstacle(0, "wedge", position, [1.0, 0.0, 0.0, 0.0], [vx, vy, 0.0])],
            ));
        }
        input
    };
    let input = run(60.0, 1.0);
    let result = migration::compute(&input.obstacles, &input.config.domain.periodic_box(), true, 60.0);
    close(result.mean_speed, 0.5, "mean speed");
    assert!((result.msd_slope - 2.0).abs() < 1e-9, "slope {}", result.msd_slope);
    let out = Scratch::new("migration");
    let inputs = vec![("wide".to_string(), run(90.0, 2.0)), ("narrow".to_string(), input)];
    replay::compare(&inputs, &out.0, &[StatName::Migration], TimeWindow::default(), &mut |_, _| {}).unwrap();
    let (header, rows) = read_csv(&out.0.join("migration.csv"));
    let (case, angle, speed) =
        (column(&header, "case"), column(&header, "opening_angle"), column(&header, "mean_speed"));
    assert_eq!(rows.len(), 2);
    assert_eq!((rows[0][case].as_str(), value(&rows[0][angle])), ("wide", 90.0));
    close(value(&rows[0][speed]), 1.0, "the wide wedge at twice the speed");
    assert_eq!((rows[1][case].as_str(), value(&rows[1][angle])), ("narrow", 60.0));
}

/// Runs overlaid by `--compare`: each run's own curve is named by the run; a curve every run has
/// alike (pdf_u's Gaussian) is drawn once under its own label, and one that differs between runs
/// (msd's slope guides start at each run's first point) stays once per run.
#[test]
fn an_overlay_draws_a_curve_common_to_every_run_once() {
    use squirm::replay::plot::{LinePanel, Series, SeriesStyle};
    let series = |label: &str, scale: f64, style| Series {
        label: label.into(),
        points: (0..5).map(|i| [i as f64, scale * i as f64]).collect(),
        style,
    };
    let figure = |data: f64, guide: f64| {
        Figure::Lines(vec![LinePanel {
            title: "constructed".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_log: false,
            y_log: false,
            series: vec![
                series("fluid", data, SeriesStyle::LineMarkers),
                series("Gaussian", 0.5, SeriesStyle::Dashed),
                series("guide", guide, SeriesStyle::Dashed),
            ],
            join_runs: false,
        }])
    };
    let overlaid = Figure::overlay(&[("dilute".into(), figure(1.0, 2.0)), ("dense".into(), figure(3.0, 4.0))]);
    let Figure::Lines(panels) = overlaid else { panic!("an overlay of line figures is a line figure") };
    let labels: Vec<&str> = panels[0].series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["dilute: fluid", "dilute: guide", "dense: fluid", "dense: guide", "Gaussian"]);
}

#[test]
fn log_axis_ticks_are_labelled_with_three_significant_digits() {
    // The MSD's lag axis had ticks such as 0.1 + 0.2 labelled 0.30000000000000004.
    use squirm::replay::plot::log_tick_label;
    let cases = [
        (0.1 + 0.2, "0.3"),
        (0.0125, "0.0125"),
        (0.012_345, "0.0123"),
        (1.0, "1"),
        (2.5, "2.5"),
        (20.0, "20"),
        (1234.7, "1235"),
        (1e-4, "0.0001"),
        (1e-5, "1e-5"),
        (2.5e6, "2.5e6"),
    ];
    for (value, label) in cases {
        assert_eq!(log_tick_label(value), label, "{value}");
    }
}
