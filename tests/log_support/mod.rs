//! Synthetic records and run folders shared by the log tests.

#![allow(dead_code)] // each test binary uses a different part of this support module

use squirm::geometry::{Axis, BodyShape};
use squirm::log::{ChannelLayout, ChannelSequences, LogMetadata, SegmentWriter};
use squirm::simulation::records::{
    DiagnosticsRecord, FieldPlaneRecord, ObstacleRecord, ObstaclesRecord, ParticleRecord, ParticlesRecord,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Deterministic pseudo-random numbers (the crate's splitmix64), so failures reproduce.
pub struct Random(squirm::random::SplitMix64);

impl Random {
    pub fn new(seed: u64) -> Self {
        Random(squirm::random::SplitMix64(seed))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in [-1, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// A float that stresses the round trip: awkward decimals, extremes, negative zero,
    /// subnormals, or a random value with all 52 mantissa bits in use.
    pub fn tricky(&mut self) -> f64 {
        const TRICKY: [f64; 10] = [
            0.1 + 0.2,
            1e-300,
            -0.0,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            -1.0 / 3.0,
            123456789.12345679,
            2.225073858507201e-308, // the largest subnormal
            0.0,
        ];
        let pick = self.next_u64();
        if pick.is_multiple_of(3) {
            TRICKY[(pick / 3 % TRICKY.len() as u64) as usize]
        } else {
            self.unit() * 10f64.powi((pick % 40) as i32 - 20)
        }
    }

    pub fn vector(&mut self) -> [f64; 3] {
        [self.tricky(), self.tricky(), self.tricky()]
    }
}

/// A fresh run folder (with an empty `log/`) for one test under cargo's per-target temporary
/// directory.
pub fn fresh_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("log-tests").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("log")).expect("create test folder");
    dir
}

pub fn metadata() -> LogMetadata {
    LogMetadata {
        config_toml: "[time]\ndt = 0.002\n".into(),
        version: "0.1.0-test".into(),
        build: BTreeMap::from([("profile".to_string(), "test".to_string())]),
        host_facts: BTreeMap::from([("threads".to_string(), "2".to_string())]),
    }
}

pub fn obstacle_shapes() -> Vec<BodyShape> {
    vec![
        BodyShape::Sphere { radius: 1.5 },
        BodyShape::Cylinder { radius: 3.0, height: 2.0 },
        BodyShape::Wedge {
            arm_length: 6.0,
            thickness: 1.0,
            opening_angle_radians: std::f64::consts::FRAC_PI_3,
            height: 2.0,
        },
    ]
}

pub fn layout(foxglove: bool) -> ChannelLayout {
    ChannelLayout {
        plane_names: vec!["mid_z".into(), "side_y".into()],
        foxglove,
        squirmer_radius: 1.0,
        obstacle_shapes: obstacle_shapes(),
    }
}

pub fn time_of(step: u64) -> f64 {
    step as f64 * 0.002
}

pub fn diagnostics(step: u64, random: &mut Random) -> DiagnosticsRecord {
    DiagnosticsRecord {
        step,
        time: time_of(step),
        kinetic_energy: random.tricky().abs(),
        max_divergence: random.tricky().abs(),
        cfl: random.unit().abs(),
        contacts: random.next_u64() % 20,
        mean_velocity: random.vector(),
        coupling_iterations: (random.next_u64() % 30) as u32,
        coupling_residual: random.tricky().abs(),
    }
}

pub fn particles(step: u64, count: u32, random: &mut Random) -> ParticlesRecord {
    ParticlesRecord {
        step,
        time: time_of(step),
        particles: (0..count)
            .map(|id| ParticleRecord {
                id,
                position: random.vector(),
                orientation: random.vector(),
                velocity: random.vector(),
                angular_velocity: random.vector(),
                force_hydro: random.vector(),
                torque_hydro: random.vector(),
                force_collision: random.vector(),
                torque_collision: random.vector(),
            })
            .collect(),
    }
}

pub fn obstacles(step: u64, random: &mut Random) -> ObstaclesRecord {
    let shapes = ["sphere", "cylinder", "wedge"];
    ObstaclesRecord {
        step,
        time: time_of(step),
        obstacles: shapes
            .iter()
            .enumerate()
            .map(|(id, shape)| {
                let angle = random.unit();
                ObstacleRecord {
                    id: id as u32,
                    shape: shape.to_string(),
                    position: random.vector(),
                    quaternion: [angle.cos(), 0.0, 0.0, angle.sin()],
                    velocity: random.vector(),
                    angular_velocity: random.vector(),
                    force_hydro: random.vector(),
                    torque_hydro: random.vector(),
                    force_collision: random.vector(),
                    torque_collision: random.vector(),
                }
            })
            .collect(),
    }
}

pub fn field(step: u64, name: &str, normal: Axis, size: [u32; 2], random: &mut Random) -> FieldPlaneRecord {
    let count = (size[0] * size[1]) as usize;
    let mut array = || (0..count).map(|_| random.tricky()).collect::<Vec<_>>();
    FieldPlaneRecord {
        step,
        time: time_of(step),
        name: name.into(),
        normal,
        coordinate: 16.0625,
        size,
        origin: [0.0625, 0.0625, 16.0625],
        spacing: 0.125,
        u: array(),
        v: array(),
        w: array(),
        p: array(),
        solid: array(),
    }
}

/// Everything one synthetic run logged, per channel, in step order.
#[derive(Default)]
pub struct Logged {
    pub diagnostics: Vec<DiagnosticsRecord>,
    pub particles: Vec<ParticlesRecord>,
    pub obstacles: Vec<ObstaclesRecord>,
    pub fields: BTreeMap<String, Vec<FieldPlaneRecord>>,
}

/// Write one segment logging `steps` (every channel at each; fields every other logged step),
/// flushing after every logged step when `flush_each` (one chunk per step).
pub fn write_segment(
    path: &Path,
    steps: impl IntoIterator<Item = u64>,
    particle_count: u32,
    foxglove: bool,
    flush_each: bool,
    start: &ChannelSequences,
    seed: u64,
) -> (Logged, ChannelSequences) {
    let mut random = Random::new(seed);
    let mut writer = SegmentWriter::create(path, &metadata(), &layout(foxglove), start).expect("create segment");
    let mut logged = Logged::default();
    for (index, step) in steps.into_iter().enumerate() {
        let record = diagnostics(step, &mut random);
        writer.write_diagnostics(&record).expect("write diagnostics");
        logged.diagnostics.push(record);
        let record = particles(step, particle_count, &mut random);
        writer.write_particles(&record).expect("write particles");
        logged.particles.push(record);
        let record = obstacles(step, &mut random);
        writer.write_obstacles(&record).expect("write obstacles");
        logged.obstacles.push(record);
        if index.is_multiple_of(2) {
            for (name, normal) in [("mid_z", Axis::Z), ("side_y", Axis::Y)] {
                let record = field(step, name, normal, [6, 4], &mut random);
                writer.write_field(&record).expect("write field");
                logged.fields.entry(name.to_string()).or_default().push(record);
            }
        }
        if flush_each {
            writer.flush().expect("flush");
        }
    }
    let sequences = writer.sequences();
    writer.finish().expect("finish segment");
    (logged, sequences)
}

/// Debug text of a value. Rust prints an f64 in the shortest form that reads back to the same
/// bits (and tells -0.0 from 0.0), so equal text means bitwise-equal floats; `==` would not
/// tell -0.0 from 0.0.
pub fn bits<T: std::fmt::Debug + ?Sized>(value: &T) -> String {
    format!("{value:?}")
}

/// (offset, total length) of every chunk record of an MCAP file, walked by the record framing.
pub fn chunk_records(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut chunks = Vec::new();
    let mut offset = 8;
    while offset + 9 <= bytes.len() {
        let length = u64::from_le_bytes(bytes[offset + 1..offset + 9].try_into().unwrap()) as usize;
        if bytes[offset] == 0x06 {
            chunks.push((offset, 9 + length));
        }
        if bytes[offset] == 0x0f {
            break; // data end: the summary follows
        }
        offset += 9 + length;
    }
    chunks
}
