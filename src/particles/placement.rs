//! The bodies of a run at t = 0: squirmers from an explicit list or a seeded random placement
//! clear of each other, of walls and of obstacles, and the obstacles with their collocation
//! points. Bad geometry is a configuration error naming the key.

use std::sync::Arc;

use crate::config::{Boundary, Config, ConfigError, Confinement, DomainConfig, ObstacleMotion, SquirmersConfig};
use crate::geometry::{
    BodyShape, PeriodicBox, Quaternion, Vector, norm, quaternion_about_z, quaternion_from_z, rotate_inverse,
};
use crate::random::SplitMix64;

use super::collocation::ShellLayout;
use super::{Body, BodyKind, Discretization, Loads, Mobility, RigidState, collocation};

/// Attempts per requested squirmer before a random placement gives up.
const ATTEMPTS_PER_SQUIRMER: usize = 2000;

/// Everything the run needs about its bodies at t = 0.
pub struct InitialBodies {
    pub bodies: Vec<Body>,
    pub obstacle_shapes: Vec<BodyShape>,
}

/// An obstacle where a squirmer may not go.
struct PlacedObstacle {
    position: Vector,
    quaternion: Quaternion,
    shape: BodyShape,
}

/// What a new squirmer must keep clear of: the obstacles, in the periodic box.
struct Surroundings<'a> {
    periodic_box: PeriodicBox,
    squirmer_radius: f64,
    obstacles: &'a [PlacedObstacle],
}

/// Build squirmers and obstacles from a validated configuration.
pub fn initial_bodies(config: &Config) -> Result<InitialBodies, ConfigError> {
    let dx = config.dx();
    let spacing = config.forcing.spacing() * dx;
    let retraction = config.forcing.retraction() * dx;
    let discretization = Discretization::of(config.forcing.coupling);
    let squirmers = &config.squirmers;
    let confined = squirmers.confine == Confinement::Monolayer;
    let mid_plane = 0.5 * config.domain.length[2];

    let mut obstacle_shapes = Vec::new();
    let mut bodies = Vec::new();
    let mut placed_obstacles: Vec<PlacedObstacle> = Vec::new();
    let periodic_box = config.domain.periodic_box();
    for (index, obstacle) in config.obstacles.iter().enumerate() {
        let key = format!("obstacles[{index}]");
        let shape = obstacle.shape.body_shape();
        let points = match shape {
            BodyShape::Sphere { radius } => collocation::sphere(radius, spacing, retraction, discretization.shells),
            _ => collocation::extruded(
                |p| shape.signed_distance(p),
                shape.in_plane_extent(),
                shape.height(),
                shape.volume(),
                discretization.lattice_spacing(dx, spacing),
                retraction,
            ),
        };
        if points.offsets.len() < 3 {
            return Err(ConfigError::new(key, "is too small for the grid: refine domain.cells"));
        }
        let quaternion = quaternion_about_z(obstacle.angle.to_radians());
        let mobility = match (obstacle.motion, confined) {
            (ObstacleMotion::Fixed, _) => Mobility::Fixed,
            (ObstacleMotion::Free, true) => Mobility::InPlane,
            (ObstacleMotion::Free, false) => Mobility::Free,
        };
        let mut position = obstacle.center;
        if confined && mobility != Mobility::Fixed {
            position[2] = mid_plane;
        }
        check_inside_walls(&config.domain, &key, position, 0.5 * shape.height())?;
        for (other, placed) in placed_obstacles.iter().enumerate() {
            let gap = norm(periodic_box.separation(placed.position, position))
                - shape.in_plane_extent()
                - placed.shape.in_plane_extent();
            if gap < config.collision.range * dx {
                return Err(ConfigError::new(
                    format!("{key}.center"),
                    format!("is too close to obstacles[{other}]: obstacle contacts are not modelled, keep them apart"),
                ));
            }
        }
        placed_obstacles.push(PlacedObstacle { position, quaternion, shape });
        let lambda = vec![[0.0; 3]; points.offsets.len()];
        bodies.push(Body {
            kind: BodyKind::Obstacle { index },
            mobility,
            density_ratio: obstacle.density_ratio,
            rigid: RigidState { position, quaternion, velocity: [0.0; 3], angular_velocity: [0.0; 3] },
            points: Arc::new(points),
            lambda,
            loads: Loads::default(),
            spin: obstacle.spin,
        });
        obstacle_shapes.push(shape);
    }

    let clearance = config.squirmers.random.as_ref().map_or(config.collision.range, |r| r.min_gap) * dx;
    let surroundings = Surroundings { periodic_box, squirmer_radius: squirmers.radius, obstacles: &placed_obstacles };
    let placements = if let Some(random) = &squirmers.random {
        let count = config.requested_squirmers();
        random_placements(&config.domain, squirmers, count, &surroundings, random.seed, clearance)?
    } else {
        let mut placements = Placed::new(periodic_box, 2.0 * squirmers.radius, squirmers.list.len());
        for (index, placement) in squirmers.list.iter().enumerate() {
            let mut position = placement.position;
            if confined {
                position[2] = mid_plane;
            }
            let key = format!("squirmers.list[{index}].position");
            check_inside_walls(&config.domain, &key, position, squirmers.radius)?;
            surroundings
                .check_clear(&placements, position, 0.0)
                .map_err(|message| ConfigError::new(key.clone(), message))?;
            placements.push((position, placement.orientation));
        }
        placements.placements
    };
    // Squirmers first: their ids are their indices.
    let mut all = squirmer_bodies(squirmers, spacing, retraction, discretization.shells, placements);
    all.append(&mut bodies);
    Ok(InitialBodies { bodies: all, obstacle_shapes })
}

/// The squirmers at their placements, with collocation points `spacing` apart and the outer
/// shell `retraction` inside the surface. The point set is built only when there is one:
/// validation sizes squirmers.radius against the box only then.
fn squirmer_bodies(
    squirmers: &SquirmersConfig,
    spacing: f64,
    retraction: f64,
    shells: ShellLayout,
    placements: Vec<(Vector, Vector)>,
) -> Vec<Body> {
    if placements.is_empty() {
        return Vec::new();
    }
    let points = Arc::new(collocation::sphere(squirmers.radius, spacing, retraction, shells));
    let mobility = if squirmers.confine == Confinement::Monolayer { Mobility::InPlane } else { Mobility::Free };
    placements
        .into_iter()
        .map(|(position, orientation)| Body {
            kind: BodyKind::Squirmer,
            mobility,
            density_ratio: squirmers.density_ratio,
            rigid: RigidState {
                position,
                quaternion: quaternion_from_z(orientation),
                velocity: [0.0; 3],
                angular_velocity: [0.0; 3],
            },
            points: Arc::clone(&points),
            lambda: vec![[0.0; 3]; points.offsets.len()],
            loads: Loads::default(),
            spin: [0.0; 3],
        })
        .collect()
}

fn check_inside_walls(domain: &DomainConfig, key: &str, position: Vector, half_height: f64) -> Result<(), ConfigError> {
    if domain.boundary[2] == Boundary::Wall {
        let lz = domain.length[2];
        if position[2] - half_height < 0.0 || position[2] + half_height > lz {
            return Err(ConfigError::new(
                key,
                format!("z = {} puts the body through a wall of the box (height {lz})", position[2]),
            ));
        }
    }
    Ok(())
}

/// The squirmers placed so far, binned by a cell list whose cells are at least one exclusion
/// distance wide, so that a candidate is checked against the squirmers of its own and the 26
/// neighbouring cells only: placing N squirmers costs O(N) checks, not O(N^2) (a million
/// attempts against tens of thousands of placed squirmers took minutes).
struct Placed {
    placements: Vec<(Vector, Vector)>,
    periodic_box: PeriodicBox,
    counts: [usize; 3],
    size: [f64; 3],
    /// Indices into `placements` by cell, ascending inside a cell.
    members: Vec<Vec<usize>>,
}

impl Placed {
    /// An empty set for squirmers that must keep centre distances of at least `reach`.
    fn new(periodic_box: PeriodicBox, reach: f64, capacity: usize) -> Self {
        let length = periodic_box.length;
        let mut counts: [usize; 3] =
            std::array::from_fn(|axis| ((length[axis] / reach).floor().max(1.0) as usize).min(1 << 20));
        // No more cells than a few per squirmer: a sparse large box gets larger cells (still at
        // least `reach` wide), not a huge empty list.
        let most = 4 * capacity.max(8);
        while counts.iter().product::<usize>() > most {
            let widest = (0..3).max_by_key(|&axis| counts[axis]).expect("three axes");
            counts[widest] = counts[widest].div_ceil(2);
        }
        let size = std::array::from_fn(|axis| length[axis] / counts[axis] as f64);
        let members = vec![Vec::new(); counts.iter().product()];
        Self { placements: Vec::with_capacity(capacity), periodic_box, counts, size, members }
    }

    fn cell(&self, position: Vector) -> [usize; 3] {
        std::array::from_fn(|axis| {
            ((position[axis] / self.size[axis]).floor().max(0.0) as usize).min(self.counts[axis] - 1)
        })
    }

    fn push(&mut self, placement: (Vector, Vector)) {
        let [i, j, k] = self.cell(placement.0);
        self.members[i + self.counts[0] * (j + self.counts[1] * k)].push(self.placements.len());
        self.placements.push(placement);
    }

    /// The lowest index of a placed squirmer closer than `distance` to `position` (centre to
    /// centre, nearest periodic image).
    fn first_within(&self, position: Vector, distance: f64) -> Option<usize> {
        let centre = self.cell(position);
        let mut found: Option<usize> = None;
        let mut visited: Vec<usize> = Vec::with_capacity(27);
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let wrapped: [usize; 3] = std::array::from_fn(|axis| {
                        (centre[axis] as i64 + [dx, dy, dz][axis]).rem_euclid(self.counts[axis] as i64) as usize
                    });
                    let cell = wrapped[0] + self.counts[0] * (wrapped[1] + self.counts[1] * wrapped[2]);
                    if visited.contains(&cell) {
                        continue;
                    }
                    visited.push(cell);
                    for &index in &self.members[cell] {
                        let (other, _) = self.placements[index];
                        if norm(self.periodic_box.separation(other, position)) < distance
                            && found.is_none_or(|lowest| index < lowest)
                        {
                            found = Some(index);
                        }
                    }
                }
            }
        }
        found
    }
}

impl Surroundings<'_> {
    /// Whether a squirmer at `position` keeps `gap` clear of the obstacles and of the squirmers
    /// already `placed` (position, orientation).
    fn check_clear(&self, placed: &Placed, position: Vector, gap: f64) -> Result<(), String> {
        let radius = self.squirmer_radius;
        for (index, obstacle) in self.obstacles.iter().enumerate() {
            let local = rotate_inverse(obstacle.quaternion, self.periodic_box.separation(obstacle.position, position));
            if obstacle.shape.signed_distance(local) < radius + gap {
                return Err(format!("overlaps obstacles[{index}]"));
            }
        }
        match placed.first_within(position, 2.0 * radius + gap) {
            Some(index) => Err(format!("overlaps squirmer {index}")),
            None => Ok(()),
        }
    }
}

/// `count` squirmers at seeded random positions and orientations, each `gap` clear of the
/// surroundings and of the others.
fn random_placements(
    domain: &DomainConfig,
    squirmers: &SquirmersConfig,
    count: usize,
    surroundings: &Surroundings,
    seed: u64,
    gap: f64,
) -> Result<Vec<(Vector, Vector)>, ConfigError> {
    let [lx, ly, lz] = domain.length;
    let radius = squirmers.radius;
    let confined = squirmers.confine == Confinement::Monolayer;
    let mut generator = SplitMix64(seed);
    let mut placed = Placed::new(surroundings.periodic_box, 2.0 * radius + gap, count);
    let walls = domain.boundary[2] == Boundary::Wall;
    let attempts = ATTEMPTS_PER_SQUIRMER * count.max(1);
    for _ in 0..attempts {
        if placed.placements.len() == count {
            break;
        }
        let x = generator.uniform() * lx;
        let y = generator.uniform() * ly;
        let z = if confined {
            0.5 * lz
        } else if walls {
            radius + gap + generator.uniform() * (lz - 2.0 * (radius + gap)).max(0.0)
        } else {
            generator.uniform() * lz
        };
        let orientation = if confined {
            let angle = 2.0 * std::f64::consts::PI * generator.uniform();
            [libm::cos(angle), libm::sin(angle), 0.0]
        } else {
            let cos = 2.0 * generator.uniform() - 1.0;
            let angle = 2.0 * std::f64::consts::PI * generator.uniform();
            let sin = (1.0 - cos * cos).max(0.0).sqrt();
            [sin * libm::cos(angle), sin * libm::sin(angle), cos]
        };
        let position = [x, y, z];
        if surroundings.check_clear(&placed, position, gap).is_ok() {
            placed.push((position, orientation));
        }
    }
    if placed.placements.len() < count {
        return Err(ConfigError::new(
            "squirmers.random",
            format!(
                "placed only {} of {count} squirmers without overlap after {attempts} attempts: lower the count or area_fraction, or min_gap",
                placed.placements.len()
            ),
        ));
    }
    Ok(placed.placements)
}
