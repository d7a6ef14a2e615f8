//! Replay end to end on a synthetic obstacle run: every statistic is written (CSV with its
//! header, PNG), the output is byte-identical when run twice, `compare` overlays two runs, and
//! bad requests and bad data give errors naming the culprit instead of panics.

use squirm::replay::{self, ReplayError, StatName, TimeWindow};
use std::path::Path;

mod common;
mod replay_support;
use replay_support::*;

/// A scratch folder, removed when the test ends.
fn scratch(name: &str) -> common::Scratch {
    common::Scratch::new("replay-test", name)
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut entries: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| {
            let entry = entry.unwrap();
            (entry.file_name().to_string_lossy().into_owned(), std::fs::read(entry.path()).unwrap())
        })
        .collect();
    entries.sort();
    entries
}

const HEADERS: [(&str, &str); 18] = [
    ("trajectory", "body,id,time,x,y,z"),
    ("speed", "time,mean_speed,speed_0"),
    ("separation", "time,separation,force_hydro_y_0,force_hydro_y_1"),
    ("c_uu", "r,c_uu,c_uu_along_x,c_uu_along_y"),
    ("g_r", "r,g"),
    ("i_p", "r,i_p,pairs"),
    ("q6", "q6_squared,probability_density"),
    ("pdf_u", "u_over_sigma,sigma_times_pdf,gaussian"),
    ("pdf_speed", "speed,probability_density"),
    ("mean_speeds", "area_fraction,mean_fluid_speed,mean_particle_speed,fluid_frames,particle_frames"),
    ("msd", "obstacle,lag_time,msd,local_slope"),
    ("p_theta", "theta,p_velocity,p_force_hydro,p_force_collision,p_force_surface"),
    ("density", "x,y,density,inside"),
    ("comoving_flow", "r_x,r_y,u_x_rel,u_y_rel,solid"),
    ("monolayer_flow", "kind,id,x,y,u,v,q6_squared"),
    ("vertical_flow", "x,z,u_x,u_z,speed"),
    ("speed_decay", "distance,mean_speed,samples"),
    ("migration", "opening_angle,mean_speed,msd_slope"),
];

/// The synthetic monolayer with a vertical plane y = 16 beside its mid-plane (the mid-plane's
/// samples relabelled), so that every statistic is available.
fn with_vertical_plane(mut input: replay::ReplayInput) -> replay::ReplayInput {
    let vertical: Vec<_> = input.fields["mid_z"]
        .iter()
        .map(|record| {
            let mut record = record.clone();
            record.name = "xz".into();
            record.normal = squirm::geometry::Axis::Y;
            record.coordinate = 16.0;
            record.origin = [record.origin[0], 16.0, record.origin[1]];
            record
        })
        .collect();
    input.fields.insert("xz".into(), vertical);
    input
}

#[test]
fn every_statistic_is_written_and_twice_gives_identical_bytes() {
    let input = with_vertical_plane(synthetic_input(400, 40, 20, 32, 7));
    assert_eq!(replay::available_stats(&input), StatName::ALL.to_vec());
    let (first, second) = (scratch("first"), scratch("second"));
    let mut calls = Vec::new();
    let summary = replay::replay(&input, &first, &[], TimeWindow { from: Some(1.0), to: None }, &mut |done, total| {
        calls.push((done, total))
    })
    .unwrap();
    assert_eq!(calls.first(), Some(&(0, 18)));
    assert_eq!(calls.last(), Some(&(18, 18)));
    assert_eq!(summary.frames.particles, 350, "frames from t = 1.0 on");
    assert_eq!(summary.obstacles.len(), 1);
    assert!((summary.obstacles[0].mean_migration_speed - 1.5).abs() < 1e-9);
    for (name, header) in HEADERS {
        let csv = std::fs::read_to_string(first.join(format!("{name}.csv"))).unwrap();
        let line = csv.lines().next().unwrap();
        assert!(line.starts_with(header), "{name}: header {line}");
        assert!(csv.lines().count() > 1, "{name} has rows");
        let png = std::fs::read(first.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(first.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["stats"].as_array().unwrap().len(), 18);
    replay::replay(&input, &second, &[], TimeWindow { from: Some(1.0), to: None }, &mut |_, _| {}).unwrap();
    let (a, b) = (files(&first), files(&second));
    assert_eq!(a.len(), 37);
    for ((name_a, bytes_a), (name_b, bytes_b)) in a.iter().zip(&b) {
        assert_eq!(name_a, name_b);
        assert!(bytes_a == bytes_b, "{name_a} differs between two replays");
    }
    let _ = std::fs::remove_dir_all(&first);
    let _ = std::fs::remove_dir_all(&second);
}

#[test]
fn compare_overlays_two_runs_in_one_plot_per_statistic() {
    let dilute = synthetic_input(150, 20, 15, 16, 1);
    let dense = synthetic_input(150, 60, 15, 16, 2);
    let out = scratch("compare");
    let stats = StatName::parse_list("g_r,msd,density,mean_speeds,p_theta").unwrap();
    replay::compare(
        &[("dilute".into(), dilute), ("dense".into(), dense)],
        &out,
        &stats,
        TimeWindow::default(),
        &mut |_, _| {},
    )
    .unwrap();
    let g_r = std::fs::read_to_string(out.join("g_r.csv")).unwrap();
    assert!(g_r.starts_with("case,r,g\n"));
    assert!(g_r.contains("\ndilute,") && g_r.contains("\ndense,"));
    for stat in &stats {
        let png = std::fs::read(out.join(format!("{stat}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["dense"]["squirmers"], 60);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn unknown_and_unavailable_statistics_are_named() {
    let error = StatName::parse_list("g_r,gr").unwrap_err();
    assert!(error.to_string().contains("`gr`"), "{error}");
    let mut input = synthetic_input(20, 10, 0, 8, 3);
    input.obstacles.clear();
    input.fields.clear();
    let available = replay::available_stats(&input);
    for stat in [
        StatName::MeanSquareDisplacement,
        StatName::DirectionDistribution,
        StatName::Density,
        StatName::FluidVelocityCorrelation,
        StatName::FluidVelocityPdf,
    ] {
        assert!(!available.contains(&stat), "{stat}");
    }
    let error = replay::replay(
        &input,
        &scratch("unavailable"),
        &[StatName::MeanSquareDisplacement],
        TimeWindow::default(),
        &mut |_, _| {},
    )
    .unwrap_err();
    assert!(matches!(error, ReplayError::Unavailable { stat: StatName::MeanSquareDisplacement, .. }), "{error}");
    assert!(error.to_string().contains("msd"));
    input.particles.truncate(1);
    input.particles[0].particles.truncate(1);
    let available = replay::available_stats(&input);
    assert!(!available.contains(&StatName::Separation) && !available.contains(&StatName::PairDistribution));
}

#[test]
fn bad_data_is_an_error_naming_the_record() {
    let mut input = synthetic_input(40, 10, 10, 8, 4);
    input.fields.get_mut("mid_z").unwrap()[1].u = vec![0.0; 3];
    let out = scratch("bad-field");
    let error =
        replay::replay(&input, &out, &[StatName::FluidVelocityCorrelation], TimeWindow::default(), &mut |_, _| {})
            .unwrap_err();
    assert!(error.to_string().contains("/fields/mid_z at step 100"), "{error}");

    let mut input = synthetic_input(40, 10, 10, 8, 4);
    input.fields.get_mut("mid_z").unwrap()[2].size = [9, 8];
    let error =
        replay::replay(&input, &out, &[StatName::FluidVelocityPdf], TimeWindow::default(), &mut |_, _| {}).unwrap_err();
    assert!(error.to_string().contains("step 200"), "{error}");

    let mut input = synthetic_input(40, 10, 10, 8, 4);
    input.particles[5].particles.pop();
    let error = replay::replay(&input, &out, &[], TimeWindow::default(), &mut |_, _| {}).unwrap_err();
    assert!(error.to_string().contains("/particles at step 50"), "{error}");

    let mut input = synthetic_input(40, 10, 10, 8, 4);
    input.obstacles[0].obstacles[0].shape = "sphere".into();
    input.obstacles.iter_mut().for_each(|frame| frame.obstacles[0].shape = "sphere".into());
    let error = replay::replay(&input, &out, &[StatName::Density], TimeWindow::default(), &mut |_, _| {}).unwrap_err();
    assert!(error.to_string().contains("obstacle 0"), "{error}");

    let mut input = synthetic_input(40, 10, 10, 8, 4);
    input.particles[3].particles[2].velocity = [f64::NAN, f64::INFINITY, 0.0];
    input.obstacles[4].obstacles[0].quaternion = [f64::NAN; 4];
    replay::replay(&input, &out, &[], TimeWindow::default(), &mut |_, _| {}).expect("non-finite values do not panic");
    let empty = replay::replay(
        &input,
        &out,
        &[StatName::PairDistribution],
        TimeWindow { from: Some(100.0), to: None },
        &mut |_, _| {},
    )
    .unwrap_err();
    assert!(empty.to_string().contains("time window"), "{empty}");
    let _ = std::fs::remove_dir_all(&out);
}
