//! Builders of synthetic logs for the replay tests: records, a monolayer configuration, and a
//! small deterministic random generator (splitmix64) so that every test input is reproducible.
#![allow(dead_code)]

use squirm::config::{Config, Confinement, CylinderSize, ObstacleConfig, ObstacleMotion, ObstacleShape, WedgeSize};
use squirm::simulation::records::{FieldPlaneRecord, ObstacleRecord, ObstaclesRecord, ParticleRecord, ParticlesRecord};

pub use squirm::random::SplitMix64;

/// A scratch folder under the system temp directory, removed when dropped.
pub struct Scratch(pub std::path::PathBuf);

impl Scratch {
    pub fn new(name: &str) -> Self {
        let path = std::env::temp_dir().join(format!("squirm-replay-values-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        Scratch(path)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A CSV file as a header and rows of text cells.
pub fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().expect("header").split(',').map(str::to_string).collect();
    (header, lines.map(|line| line.split(',').map(str::to_string).collect()).collect())
}

/// The index of the column called `name`.
pub fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|c| c == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// A cell as a number.
pub fn value(cell: &str) -> f64 {
    cell.parse().unwrap_or_else(|_| panic!("not a number: {cell}"))
}

/// Equal to 1e-9 relative (absolute near zero).
pub fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{what}: {a} against {b}");
}

/// Standard normal numbers from the crate's generator, by Box-Muller.
pub trait Normal {
    fn normal(&mut self) -> f64;
}

impl Normal for SplitMix64 {
    fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

pub fn particle(id: u32, position: [f64; 3], velocity: [f64; 3]) -> ParticleRecord {
    ParticleRecord {
        id,
        position,
        orientation: [1.0, 0.0, 0.0],
        velocity,
        angular_velocity: [0.0; 3],
        force_hydro: [0.0; 3],
        torque_hydro: [0.0; 3],
        force_collision: [0.0; 3],
        torque_collision: [0.0; 3],
    }
}

pub fn particles_frame(step: u64, time: f64, particles: Vec<ParticleRecord>) -> ParticlesRecord {
    ParticlesRecord { step, time, particles }
}

pub fn obstacle(id: u32, shape: &str, position: [f64; 3], quaternion: [f64; 4], velocity: [f64; 3]) -> ObstacleRecord {
    ObstacleRecord {
        id,
        shape: shape.to_string(),
        position,
        quaternion,
        velocity,
        angular_velocity: [0.0; 3],
        force_hydro: [0.0; 3],
        torque_hydro: [0.0; 3],
        force_collision: [0.0; 3],
        torque_collision: [0.0; 3],
    }
}

pub fn obstacles_frame(step: u64, time: f64, obstacles: Vec<ObstacleRecord>) -> ObstaclesRecord {
    ObstaclesRecord { step, time, obstacles }
}

/// A z plane record through z = 4 (the middle of the synthetic box), x fastest.
pub fn plane(
    step: u64,
    time: f64,
    size: [usize; 2],
    spacing: f64,
    u: &[f64],
    v: &[f64],
    solid: &[f64],
) -> FieldPlaneRecord {
    let zeros = vec![0.0; size[0] * size[1]];
    let coordinate = 4.0;
    FieldPlaneRecord {
        step,
        time,
        name: "mid_z".into(),
        normal: squirm::geometry::Axis::Z,
        coordinate,
        size: [size[0] as u32, size[1] as u32],
        origin: [0.5 * spacing, 0.5 * spacing, coordinate],
        spacing,
        u: u.to_vec(),
        v: v.to_vec(),
        w: zeros.clone(),
        p: zeros,
        solid: solid.to_vec(),
    }
}

/// A periodic-in-x-y monolayer configuration of the given box.
pub fn monolayer_config(length: [f64; 3]) -> Config {
    let mut config = Config::default();
    config.domain.length = length;
    config.squirmers.confine = Confinement::Monolayer;
    config.squirmers.radius = 1.0;
    config
}

/// A wedge obstacle entry (defaults of the configuration: l = 6, w = 1, 60 degrees, h = 2).
pub fn wedge_config(center: [f64; 3]) -> ObstacleConfig {
    ObstacleConfig {
        shape: ObstacleShape::Wedge(WedgeSize::default()),
        center,
        motion: ObstacleMotion::Free,
        angle: 0.0,
        density_ratio: 1.0,
        spin: [0.0; 3],
    }
}

/// A cylinder obstacle entry.
pub fn cylinder_config(center: [f64; 3], radius: f64, height: f64) -> ObstacleConfig {
    ObstacleConfig {
        shape: ObstacleShape::Cylinder(CylinderSize { radius, height }),
        center,
        motion: ObstacleMotion::Free,
        angle: 0.0,
        density_ratio: 1.0,
        spin: [0.0; 3],
    }
}

/// Centres of a hexagonal lattice of `columns` x `rows` (rows even) with bond length `spacing`,
/// and the periodic box that fits it exactly.
pub fn hexagonal_lattice(columns: usize, rows: usize, spacing: f64, z: f64) -> (Vec<[f64; 3]>, [f64; 2]) {
    let row_height = spacing * 3.0_f64.sqrt() / 2.0;
    let mut points = Vec::new();
    for j in 0..rows {
        for i in 0..columns {
            let shift = if j % 2 == 1 { 0.5 * spacing } else { 0.0 };
            points.push([spacing * i as f64 + shift + 0.25 * spacing, row_height * (j as f64 + 0.5), z]);
        }
    }
    (points, [spacing * columns as f64, row_height * rows as f64])
}

/// A synthetic monolayer run with one wedge obstacle: `squirmers` swimming at unit speed along
/// slowly turning directions, the wedge circling and turning, and a z plane of `plane_size`
/// samples every `plane_every` frames with a solid mask around each squirmer. Deterministic for
/// a given seed.
pub fn synthetic_input(
    frames: usize,
    squirmers: usize,
    plane_every: usize,
    plane_size: usize,
    seed: u64,
) -> squirm::replay::ReplayInput {
    let length = [32.0, 32.0, 8.0];
    let mut config = monolayer_config(length);
    let centre = [16.0, 16.0, 4.0];
    config.obstacles.push(wedge_config(centre));
    let mut random = SplitMix64(seed);
    let side = (squirmers as f64).sqrt().ceil() as usize;
    let starts: Vec<[f64; 3]> = (0..squirmers)
        .map(|k| {
            let (i, j) = (k % side, k / side);
            [
                (i as f64 + 0.5 + 0.2 * random.normal()) * length[0] / side as f64,
                (j as f64 + 0.5 + 0.2 * random.normal()) * length[1] / side as f64,
                centre[2],
            ]
        })
        .collect();
    let headings: Vec<f64> = (0..squirmers).map(|_| 2.0 * std::f64::consts::PI * random.uniform()).collect();
    let turn_rates: Vec<f64> = (0..squirmers).map(|_| 0.5 * random.normal()).collect();
    let frame_time = 0.02;
    let mut input = squirm::replay::ReplayInput { config, ..Default::default() };
    let mut planes = Vec::new();
    for frame in 0..frames {
        let step = 10 * frame as u64;
        let time = frame_time * frame as f64;
        let particles = (0..squirmers)
            .map(|k| {
                // Heading theta(t) = theta0 + w t; position integrates the unit velocity exactly.
                let (theta0, rate) = (headings[k], turn_rates[k]);
                let theta = theta0 + rate * time;
                let (dx, dy) = if rate.abs() > 1e-9 {
                    ((theta.sin() - theta0.sin()) / rate, (theta0.cos() - theta.cos()) / rate)
                } else {
                    (theta0.cos() * time, theta0.sin() * time)
                };
                let position =
                    [(starts[k][0] + dx).rem_euclid(length[0]), (starts[k][1] + dy).rem_euclid(length[1]), centre[2]];
                let mut record = particle(k as u32, position, [theta.cos(), theta.sin(), 0.0]);
                record.orientation = [theta.cos(), theta.sin(), 0.0];
                record.force_hydro = [0.1 * theta.sin(), -0.1 * theta.cos(), 0.0];
                record
            })
            .collect::<Vec<_>>();
        let angle = 0.3 * time;
        let orbit = 0.5 * time;
        let mut wedge = obstacle(
            0,
            "wedge",
            [
                (centre[0] + 3.0 * orbit.cos()).rem_euclid(length[0]),
                (centre[1] + 3.0 * orbit.sin()).rem_euclid(length[1]),
                centre[2],
            ],
            squirm::geometry::quaternion_about_z(angle),
            [-1.5 * orbit.sin(), 1.5 * orbit.cos(), 0.0],
        );
        wedge.force_hydro = [random.normal(), random.normal(), 0.0];
        wedge.force_collision = if frame % 3 == 0 { [0.0; 3] } else { [random.normal(), random.normal(), 0.0] };
        if plane_every > 0 && frame % plane_every == 0 {
            let spacing = length[0] / plane_size as f64;
            let count = plane_size * plane_size;
            let (mut u, mut v, mut solid) = (vec![0.0; count], vec![0.0; count], vec![0.0; count]);
            for j in 0..plane_size {
                for i in 0..plane_size {
                    let (x, y) = (spacing * (i as f64 + 0.5), spacing * (j as f64 + 0.5));
                    let phase = 2.0 * std::f64::consts::PI / length[0];
                    u[i + plane_size * j] = (phase * x).sin() * (phase * y + time).cos() + 0.1 * random.normal();
                    v[i + plane_size * j] = -(phase * x + time).cos() * (phase * y).sin() + 0.1 * random.normal();
                }
            }
            let reach = (1.0 / spacing).ceil() as i64;
            for p in &particles {
                let (ci, cj) = ((p.position[0] / spacing) as i64, (p.position[1] / spacing) as i64);
                for dj in -reach..=reach {
                    for di in -reach..=reach {
                        let (i, j) = ((ci + di).rem_euclid(plane_size as i64), (cj + dj).rem_euclid(plane_size as i64));
                        let (x, y) = (spacing * (i as f64 + 0.5), spacing * (j as f64 + 0.5));
                        let (mut ddx, mut ddy) = (x - p.position[0], y - p.position[1]);
                        ddx -= length[0] * (ddx / length[0]).round();
                        ddy -= length[1] * (ddy / length[1]).round();
                        if ddx * ddx + ddy * ddy < 1.0 {
                            solid[i as usize + plane_size * j as usize] = 1.0;
                        }
                    }
                }
            }
            planes.push(plane(step, time, [plane_size, plane_size], spacing, &u, &v, &solid));
        }
        input.particles.push(particles_frame(step, time, particles));
        input.obstacles.push(obstacles_frame(step, time, vec![wedge]));
        input.diagnostics.push(squirm::simulation::records::DiagnosticsRecord {
            step,
            time,
            kinetic_energy: 1.0,
            max_divergence: 0.0,
            cfl: 0.1,
            contacts: 0,
            mean_velocity: [0.0; 3],
            coupling_iterations: 0,
            coupling_residual: 0.0,
        });
    }
    input.fields.insert("mid_z".into(), planes);
    input
}
