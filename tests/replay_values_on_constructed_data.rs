//! The numbers of the replay statistics that tests/replay_statistics.rs does not check (i_p,
//! pdf_u, pdf_speed, mean_speeds, density, speed, separation, trajectory), each on constructed
//! data whose answer is known by hand, and the run-level options: the time window (`--from` /
//! `--to`), the output folder (`--out`) and `--compare`, through `replay::replay` and
//! `replay::compare`, reading the CSV files back.
//!
//! Checked against hand mutations of src/replay (each reverted; each made the named test fail):
//! - i_p.rs: no division by the mean square (`sum / count`): `i_p_of_a_cosine_wave_is_its_cosine`;
//! - pdf_u.rs: the solid mask ignored in the moments (`if true || plane.is_fluid(index)`):
//!   `pdf_u_of_four_values_...`;
//! - pdf_speed.rs: the histogram from 0.1 instead of 0: `pdf_speed_bins_known_speeds`;
//! - mean_speeds.rs: |U_p| without its z component, or the solid mask ignored:
//!   `speed_series_and_mean_speeds_of_known_speeds`;
//! - body_frame.rs: `rotate` instead of `rotate_inverse`: `density_map_counts_the_body_frame_position`;
//! - separation.rs: the plain difference instead of the minimum image: `separation_uses_the_minimum_image`;
//! - trajectory.rs: squirmer positions not unwrapped: `trajectory_unwraps_periodic_crossings`;
//! - mod.rs, `TimeWindow::select`: `to` exclusive (`< to`) or `from` exclusive (`<= from`):
//!   `window_and_out_folder_select_frames`.

use squirm::geometry::PeriodicBox;
use squirm::geometry::quaternion_about_z;
use squirm::replay::g_r::DistanceBins;
use squirm::replay::{
    self, ReplayInput, StatName, TimeWindow, i_p, mean_speeds, pdf_speed, pdf_u, separation, speed, trajectory,
};
use squirm::simulation::records::ParticlesRecord;
use std::f64::consts::PI;

mod replay_support;
use replay_support::*;

fn planar_box(length: [f64; 2]) -> PeriodicBox {
    PeriodicBox { length: [length[0], length[1], 10.0], periodic: [true, true, false] }
}

/// N = 24 particles on a periodic chain along x (spacing s = 2.04), velocity cos(k x) e_x with
/// k = 2 pi 3 / (N s). Every unordered pair at minimum-image distance m s (m < N/2) is one of N,
/// and sum_i cos(k x_i) cos(k x_i + k m s) = (N/2) cos(k m s) (discrete orthogonality), while
/// the mean square is 1/2: I_p(m s) = cos(k m s) exactly.
#[test]
fn i_p_of_a_cosine_wave_is_its_cosine() {
    let (count, spacing) = (24, 2.04);
    let length = count as f64 * spacing;
    let k = 2.0 * PI * 3.0 / length;
    let frame = particles_frame(
        0,
        0.0,
        (0..count)
            .map(|i| {
                let x = spacing * i as f64;
                particle(i as u32, [x, 5.0, 4.0], [(k * x).cos(), 0.0, 0.0])
            })
            .collect(),
    );
    let bins = DistanceBins { width: 0.5, max_distance: 0.5 * length - 0.1, planar: true };
    let result = i_p::compute(&[frame], &planar_box([length, 40.0]), &bins);
    let mut rings = 0;
    for ((r, correlation), pairs) in result.r.iter().zip(&result.correlation).zip(&result.pairs) {
        if *pairs == 0 {
            assert!(correlation.is_nan(), "ring {r} without pairs must be NaN");
            continue;
        }
        let m = (r / spacing).round();
        assert_eq!(*pairs, count as u64, "ring {r}");
        close(*correlation, (k * m * spacing).cos(), &format!("I_p at r = {m} s"));
        rings += 1;
    }
    assert_eq!(rings, 11, "distances s .. 11 s");
}

/// A plane whose fluid samples take the values -3, -1, 1, 3 equally often (mean 0, sigma' =
/// sqrt 5), and whose solid samples carry u = 100 that must be left out: u'/sigma' =
/// +-1/sqrt5, +-3/sqrt5 fall in four bins of width 0.2, each with density 0.25 / 0.2.
#[test]
fn pdf_u_of_four_values_fills_four_bins_and_skips_solid_samples() {
    let size = 8;
    let mut u = vec![0.0; size * size];
    let mut solid = vec![0.0; size * size];
    for (index, value) in u.iter_mut().enumerate() {
        *value = [-3.0, -1.0, 1.0, 3.0][index % 4];
        if index / size == 0 {
            *value = 100.0;
            solid[index] = 1.0;
        }
    }
    let record = plane(0, 0.0, [size, size], 1.0, &u, &vec![0.0; size * size], &solid);
    let pdf = pdf_u::compute(&[record]).unwrap();
    assert_eq!(pdf.samples, (size * size - size) as u64);
    close(pdf.mean, 0.0, "mean");
    close(pdf.sigma, 5.0_f64.sqrt(), "sigma'");
    let density = pdf.histogram.density();
    let centres = pdf.histogram.centres();
    for target in [-3.0, -1.0, 1.0, 3.0].map(|v: f64| v / 5.0_f64.sqrt()) {
        let bin = centres.iter().position(|c| (c - target).abs() < 0.1).expect("a bin");
        close(density[bin], 0.25 / 0.2, &format!("density at {target}"));
    }
    assert_eq!(density.iter().filter(|d| **d > 0.0).count(), 4);
}

fn speed_frames() -> Vec<ParticlesRecord> {
    // Speeds 0.5, 1.7, 3.0 in frame 0 and 1.0, 1.0, 1.0 in frame 1 (in varied directions).
    let velocities =
        [[[0.3, 0.4, 0.0], [0.0, -1.7, 0.0], [0.0, 0.0, 3.0]], [[-1.0, 0.0, 0.0], [0.6, 0.0, 0.8], [0.0, 1.0, 0.0]]];
    velocities
        .iter()
        .enumerate()
        .map(|(f, frame)| {
            particles_frame(
                f as u64,
                0.5 * f as f64,
                frame.iter().enumerate().map(|(id, v)| particle(id as u32, [4.0 * id as f64, 3.0, 4.0], *v)).collect(),
            )
        })
        .collect()
}

/// |U_p| = 0.5, 1.7, 3, 1, 1, 1 in 50 bins over [0, 3] (width 0.06): bins 8, 16, 28 and 49
/// (the largest speed in the last bin) with densities 1/6, 3/6, 1/6, 1/6 over 0.06.
#[test]
fn pdf_speed_bins_known_speeds() {
    let histogram = pdf_speed::compute(&speed_frames());
    assert_eq!((histogram.low, histogram.high, histogram.counts.len()), (0.0, 3.0, 50));
    let density = histogram.density();
    for (bin, share) in [(8, 1.0), (16, 3.0), (28, 1.0), (49, 1.0)] {
        close(density[bin], share / 6.0 / 0.06, &format!("bin {bin}"));
    }
    assert_eq!(histogram.counts.iter().sum::<u64>(), 6);
}

/// Per frame: mean speed (0.5 + 1.7 + 3)/3 = 1.7333 and 1; each squirmer's own speeds.
#[test]
fn speed_series_and_mean_speeds_of_known_speeds() {
    let frames = speed_frames();
    let series = speed::compute(&frames);
    assert_eq!(series.times, vec![0.0, 0.5]);
    close(series.mean_speed[0], 5.2 / 3.0, "mean speed frame 0");
    close(series.mean_speed[1], 1.0, "mean speed frame 1");
    close(series.speeds[1].1[0], 1.7, "speed of squirmer 1, frame 0");
    close(series.speeds[2].1[1], 1.0, "speed of squirmer 2, frame 1");
    // Time mean of the per-frame means: (5.2/3 + 1)/2; fluid: |(3, 4)| = 5 on fluid samples, the
    // solid ones (|u| = 100) left out, over two planes.
    let size = 4;
    let mut u = vec![3.0; size * size];
    let mut solid = vec![0.0; size * size];
    u[5] = 100.0;
    solid[5] = 1.0;
    let planes: Vec<_> =
        (0..2).map(|f| plane(f, 0.5 * f as f64, [size, size], 1.0, &u, &vec![4.0; size * size], &solid)).collect();
    let speeds = mean_speeds::compute(&frames, &planes, 0.1, true).unwrap();
    close(speeds.particles, (5.2 / 3.0 + 1.0) / 2.0, "<mean |U_p|>");
    close(speeds.fluid, 5.0, "<mean |u|>");
}

/// Two squirmers 2 apart across the periodic x boundary (x = 1 and x = 31 in a box of 32): the
/// minimum-image distance is 2, not 30; the y forces pass through.
#[test]
fn separation_uses_the_minimum_image() {
    let frames: Vec<ParticlesRecord> = (0..3)
        .map(|f| {
            let mut a = particle(0, [1.0, 5.0, 4.0], [0.0; 3]);
            let mut b = particle(1, [31.0 - 0.5 * f as f64, 5.0, 4.0], [0.0; 3]);
            a.force_hydro = [0.0, 0.25 * f as f64, 0.0];
            b.force_hydro = [0.0, -0.25 * f as f64, 0.0];
            particles_frame(f, f as f64, vec![a, b])
        })
        .collect();
    let pair = separation::compute(&frames, &planar_box([32.0, 32.0])).expect("a pair");
    assert_eq!(pair.ids, [0, 1]);
    for f in 0..3 {
        close(pair.distance[f], 2.0 + 0.5 * f as f64, "distance");
        close(pair.force_hydro_y[0][f], 0.25 * f as f64, "F_H,y of 0");
        close(pair.force_hydro_y[1][f], -0.25 * f as f64, "F_H,y of 1");
    }
}

/// A squirmer stepping +3.1 in x per frame for 30 frames crosses the box of 32 twice: the
/// unwrapped track is x0 + 3.1 f, wrapped positions notwithstanding; y, z stay.
#[test]
fn trajectory_unwraps_periodic_crossings() {
    let frames: Vec<ParticlesRecord> = (0..30)
        .map(|f| {
            let x = (20.0 + 3.1 * f as f64).rem_euclid(32.0);
            particles_frame(f, 0.1 * f as f64, vec![particle(0, [x, 7.0, 4.0], [31.0, 0.0, 0.0])])
        })
        .collect();
    let tracks = trajectory::compute(&frames, &[], &[], &planar_box([32.0, 32.0]), true).tracks;
    assert_eq!(tracks.len(), 1);
    assert_eq!((tracks[0].body, tracks[0].id), ("squirmer", 0));
    for (f, position) in tracks[0].positions.iter().enumerate() {
        close(position[0], 20.0 + 3.1 * f as f64, &format!("x at frame {f}"));
        close(position[1], 7.0, "y");
    }
}

/// A cylinder obstacle turned by 90 degrees about z, with one squirmer at lab offset (3.2, 1.1)
/// from it in each of two frames (the obstacle moving across the periodic boundary between them):
/// in the body frame the squirmer sits at (1.1, -3.2), in the map cell centred at (1.25, -3.25)
/// (cells 0.5 = a/2), with n / n0 = frames / (frames cell^2 n0), n0 = 1 / (32 x 32): 4096 there and
/// 0 elsewhere. Checked through `replay::replay` with an output folder (`--out`).
#[test]
fn density_map_counts_the_body_frame_position() {
    let mut config = monolayer_config([32.0, 32.0, 8.0]);
    config.obstacles.push(cylinder_config([16.0, 16.0, 4.0], 2.0, 2.0));
    let mut input = ReplayInput { config, ..Default::default() };
    for (f, centre) in [[16.0, 16.0], [31.0, 0.5]].iter().enumerate() {
        let (step, time) = (f as u64, f as f64);
        let lab = [(centre[0] + 3.2_f64).rem_euclid(32.0), (centre[1] + 1.1_f64).rem_euclid(32.0), 4.0];
        input.particles.push(particles_frame(step, time, vec![particle(0, lab, [1.0, 0.0, 0.0])]));
        input.obstacles.push(obstacles_frame(
            step,
            time,
            vec![obstacle(0, "cylinder", [centre[0], centre[1], 4.0], quaternion_about_z(0.5 * PI), [0.0; 3])],
        ));
    }
    let out = Scratch::new("density");
    replay::replay(&input, &out.0, &[StatName::Density], TimeWindow::default(), &mut |_, _| {}).unwrap();
    let (header, rows) = read_csv(&out.0.join("density.csv"));
    let (x, y, density) = (column(&header, "x"), column(&header, "y"), column(&header, "density"));
    let mut found = 0;
    for row in &rows {
        let (cx, cy, n) = (value(&row[x]), value(&row[y]), value(&row[density]));
        if (cx - 1.25).abs() < 1e-9 && (cy + 3.25).abs() < 1e-9 {
            close(n, 4096.0, "n / n0 at the squirmer's body-frame cell");
            found += 1;
        } else {
            assert_eq!(n, 0.0, "cell ({cx}, {cy})");
        }
    }
    assert_eq!(found, 1, "the cell at (1.25, -3.25) must be in the map");
}

/// 3 squirmers of radius 1 moving at constant speeds 0.5, 1.7 and 3 through 11 frames at t = 0,
/// 0.1, .., 1: `--from 0.3 --to 0.6` (inclusive) keeps the 4 frames 0.3 .. 0.6, and the speed and
/// mean_speeds tables say so; the area fraction is 3 pi / (32 x 32).
fn three_speeds(scale: f64) -> ReplayInput {
    let mut input = ReplayInput { config: monolayer_config([32.0, 32.0, 8.0]), ..Default::default() };
    for f in 0..11 {
        // f / 10 rounds to the doubles 0.3 and 0.6 exactly: the window's ends are hit exactly.
        let time = f as f64 / 10.0;
        let particles = [0.5, 1.7, 3.0]
            .iter()
            .enumerate()
            .map(|(id, s)| {
                let speed = s * scale;
                particle(
                    id as u32,
                    [(4.0 + speed * time).rem_euclid(32.0), 4.0 + 8.0 * id as f64, 4.0],
                    [speed, 0.0, 0.0],
                )
            })
            .collect();
        input.particles.push(particles_frame(10 * f as u64, time, particles));
    }
    input
}

#[test]
fn window_and_out_folder_select_frames() {
    let out = Scratch::new("window");
    let window = TimeWindow { from: Some(0.3), to: Some(0.6) };
    let stats = [StatName::Speed, StatName::MeanSpeeds];
    let summary = replay::replay(&three_speeds(1.0), &out.0, &stats, window, &mut |_, _| {}).unwrap();
    assert_eq!(summary.frames.particles, 4);
    let (header, rows) = read_csv(&out.0.join("speed.csv"));
    let times: Vec<f64> = rows.iter().map(|row| value(&row[column(&header, "time")])).collect();
    assert_eq!(times.len(), 4, "times {times:?}");
    for (time, expected) in times.iter().zip([0.3, 0.4, 0.5, 0.6]) {
        close(*time, expected, "windowed time");
    }
    for row in &rows {
        close(value(&row[column(&header, "mean_speed")]), 5.2 / 3.0, "mean speed");
        close(value(&row[column(&header, "speed_2")]), 3.0, "speed of squirmer 2");
    }
    let (header, rows) = read_csv(&out.0.join("mean_speeds.csv"));
    assert_eq!(rows.len(), 1);
    close(value(&rows[0][column(&header, "area_fraction")]), 3.0 * PI / 1024.0, "area fraction");
    close(value(&rows[0][column(&header, "mean_particle_speed")]), 5.2 / 3.0, "mean particle speed");
    assert_eq!(value(&rows[0][column(&header, "particle_frames")]), 4.0);
    assert!(out.0.join("speed.png").is_file() && out.0.join("summary.json").is_file());
}

/// `--compare`: two runs (speeds x1 and x2) in one table with a `case` column, each case with its
/// own values, and one summary per run.
#[test]
fn compare_keeps_each_runs_values() {
    let out = Scratch::new("compare");
    let inputs = vec![("slow".to_string(), three_speeds(1.0)), ("fast".to_string(), three_speeds(2.0))];
    replay::compare(&inputs, &out.0, &[StatName::MeanSpeeds, StatName::Speed], TimeWindow::default(), &mut |_, _| {})
        .unwrap();
    let (header, rows) = read_csv(&out.0.join("mean_speeds.csv"));
    assert_eq!(header[0], "case");
    assert_eq!(rows.len(), 2);
    for (row, (case, factor)) in rows.iter().zip([("slow", 1.0), ("fast", 2.0)]) {
        assert_eq!(row[0], case);
        close(value(&row[column(&header, "mean_particle_speed")]), factor * 5.2 / 3.0, case);
    }
    let (header, rows) = read_csv(&out.0.join("speed.csv"));
    assert_eq!(rows.len(), 22, "11 frames per run");
    for row in &rows {
        let factor = if row[0] == "slow" { 1.0 } else { 2.0 };
        close(value(&row[column(&header, "speed_1")]), factor * 1.7, &row[0]);
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.0.join("summary.json")).unwrap()).unwrap();
    assert!(summary.get("slow").is_some() && summary.get("fast").is_some(), "{summary}");
}
