//! Builders of synthetic logs for the replay tests: records, a monolayer configuration, and a
//! small deterministic random generator (splitmix64) so that every test input is reproducible.
#![allow(dead_code)]

use squirm::config::{Config, Confinement, ObstacleConfig, ObstacleMotion, ObstacleShape};
use squirm::log::records::{
    FieldPlaneRecord, ObstacleRecord, ObstaclesRecord, ParticleRecord, ParticlesRecord, encode_f64s,
};

/// splitmix64: a tiny, well-mixed 64-bit generator.
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal by Box-Muller.
    pub fn normal(&mut self) -> f64 {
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

/// A z plane record through z = `coordinate`, x fastest.
pub fn plane(
    step: u64,
    time: f64,
    size: [usize; 2],
    spacing: f64,
    coordinate: f64,
    u: &[f64],
    v: &[f64],
    solid: &[f64],
) -> FieldPlaneRecord {
    let zeros = vec![0.0; size[0] * size[1]];
    FieldPlaneRecord {
        step,
        time,
        name: "mid_z".into(),
        normal: "z".into(),
        coordinate,
        size: [size[0] as u32, size[1] as u32],
        origin: [0.5 * spacing, 0.5 * spacing, coordinate],
        spacing,
        u: encode_f64s(u),
        v: encode_f64s(v),
        w: encode_f64s(&zeros),
        p: encode_f64s(&zeros),
        solid: encode_f64s(solid),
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
        shape: ObstacleShape::Wedge,
        center,
        motion: ObstacleMotion::Free,
        angle: 0.0,
        density_ratio: 1.0,
        radius: None,
        height: Some(2.0),
        arm_length: Some(6.0),
        thickness: Some(1.0),
        opening_angle: Some(60.0),
    }
}

/// A cylinder obstacle entry.
pub fn cylinder_config(center: [f64; 3], radius: f64, height: f64) -> ObstacleConfig {
    ObstacleConfig {
        shape: ObstacleShape::Cylinder,
        center,
        motion: ObstacleMotion::Free,
        angle: 0.0,
        density_ratio: 1.0,
        radius: Some(radius),
        height: Some(height),
        arm_length: None,
        thickness: None,
        opening_angle: None,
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
