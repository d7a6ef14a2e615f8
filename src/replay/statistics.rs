//! The statistics of replay, each described once by its row of [`STATISTICS`]: its name, what
//! the run must hold for it, the channels it reads inside the time window and how its table and
//! figure come from the records (the computation itself is in the statistic's own module).

use super::{
    ReplayError, Selection, StatName, StatOutput, c_uu, comoving_flow, concentration, density, first_obstacle_shape,
    g_r, i_p, mean_speeds, migration, monolayer_flow, msd, p_theta, pdf_speed, pdf_u, q6, separation, speed,
    trajectory, vertical_flow,
};
use crate::config::ObstacleShape;

/// What the run holds, for the statistics' requirements.
pub(super) struct Content {
    pub(super) squirmers: usize,
    pub(super) obstacles: usize,
    pub(super) obstacle_frames: usize,
    /// A field plane normal to z with records.
    pub(super) plane: bool,
    /// Squirmers confined to a monolayer.
    pub(super) planar: bool,
    /// A field plane normal to x or y with records.
    pub(super) vertical_plane: bool,
    /// A plane record through the first squirmer's swimming axis (`comoving_flow::find`).
    pub(super) axis_plane: bool,
}

/// The channels a statistic reads inside the time window: one of them empty is an error.
#[derive(Clone, Copy)]
pub(super) struct Reads {
    pub(super) particles: bool,
    pub(super) obstacles: bool,
    pub(super) plane: bool,
}

const PARTICLES: Reads = Reads { particles: true, obstacles: false, plane: false };
const PLANE: Reads = Reads { particles: false, obstacles: false, plane: true };
const OBSTACLES: Reads = Reads { particles: false, obstacles: true, plane: false };
const PARTICLES_AND_OBSTACLES: Reads = Reads { particles: true, obstacles: true, plane: false };
const PARTICLES_AND_PLANE: Reads = Reads { particles: true, obstacles: false, plane: true };
/// Trajectories read squirmers, obstacles or both, and check that themselves.
const EITHER: Reads = Reads { particles: false, obstacles: false, plane: false };

/// One statistic, described once: its name, what the run must hold for it, what it reads and
/// how its table and figure come from the windowed records. Adding a statistic is its module
/// and a row here.
pub(super) struct Statistic {
    pub(super) stat: StatName,
    /// The contract's name, also the file stem of its outputs.
    pub(super) name: &'static str,
    /// Why the run's content does not allow it, or `None` when it does.
    pub(super) requirement: fn(&Content) -> Option<&'static str>,
    pub(super) reads: Reads,
    pub(super) compute: fn(&Selection) -> Result<StatOutput, ReplayError>,
}

const STATISTICS: [Statistic; 18] = [
    Statistic {
        stat: StatName::Trajectory,
        name: "trajectory",
        requirement: |run| (run.squirmers + run.obstacles == 0).then_some("the log has no squirmer or obstacle frames"),
        reads: EITHER,
        compute: |selection| {
            if selection.particles.is_empty() && selection.obstacles.is_empty() {
                return Err(no_frames(StatName::Trajectory, "/particles or /obstacles"));
            }
            let shapes: Vec<_> = selection.config.obstacles.iter().map(|o| Some(o.shape.body_shape())).collect();
            let tracks = trajectory::compute(
                selection.particles,
                selection.obstacles,
                &shapes,
                &selection.periodic,
                selection.planar,
            );
            Ok(trajectory::output(&tracks))
        },
    },
    Statistic {
        stat: StatName::Speed,
        name: "speed",
        requirement: |run| (run.squirmers == 0).then_some("the log has no squirmer frames"),
        reads: PARTICLES,
        compute: |selection| Ok(speed::output(&speed::compute(selection.particles))),
    },
    Statistic {
        stat: StatName::Separation,
        name: "separation",
        requirement: |run| (run.squirmers < 2).then_some("it needs at least two squirmers"),
        reads: PARTICLES,
        compute: |selection| {
            let pair = separation::compute(selection.particles, &selection.periodic).ok_or_else(|| {
                ReplayError::Unavailable {
                    stat: StatName::Separation,
                    reason: "it needs at least two squirmers".into(),
                }
            })?;
            Ok(separation::output(&pair))
        },
    },
    Statistic {
        stat: StatName::FluidVelocityCorrelation,
        name: "c_uu",
        requirement: |run| (!run.plane).then_some("the log has no field plane normal to z"),
        reads: PLANE,
        compute: |selection| Ok(c_uu::output(&c_uu::compute(selection.plane)?)),
    },
    Statistic {
        stat: StatName::PairDistribution,
        name: "g_r",
        requirement: |run| (run.squirmers < 2).then_some("it needs at least two squirmers"),
        reads: PARTICLES,
        compute: |selection| {
            let bins = distance_bins(selection, selection.config.squirmers.radius / 20.0);
            Ok(g_r::output(&g_r::compute(selection.particles, &selection.periodic, &bins)))
        },
    },
    Statistic {
        stat: StatName::ParticleVelocityCorrelation,
        name: "i_p",
        requirement: |run| (run.squirmers < 2).then_some("it needs at least two squirmers"),
        reads: PARTICLES,
        compute: |selection| {
            let bins = distance_bins(selection, selection.config.squirmers.radius / 10.0);
            Ok(i_p::output(&i_p::compute(selection.particles, &selection.periodic, &bins)))
        },
    },
    Statistic {
        stat: StatName::BondOrder,
        name: "q6",
        requirement: |run| (run.squirmers <= q6::NEIGHBOURS).then_some("it needs at least seven squirmers"),
        reads: PARTICLES,
        compute: |selection| Ok(q6::output(&q6::compute(selection.particles, &selection.periodic))),
    },
    Statistic {
        stat: StatName::FluidVelocityPdf,
        name: "pdf_u",
        requirement: |run| (!run.plane).then_some("the log has no field plane normal to z"),
        reads: PLANE,
        compute: |selection| Ok(pdf_u::output(&pdf_u::compute(selection.plane)?)),
    },
    Statistic {
        stat: StatName::ParticleSpeedPdf,
        name: "pdf_speed",
        requirement: |run| (run.squirmers == 0).then_some("the log has no squirmer frames"),
        reads: PARTICLES,
        compute: |selection| Ok(pdf_speed::output(&pdf_speed::compute(selection.particles))),
    },
    Statistic {
        stat: StatName::MeanSpeeds,
        name: "mean_speeds",
        requirement: |run| (run.squirmers == 0).then_some("the log has no squirmer frames"),
        reads: PARTICLES,
        compute: |selection| {
            let squirmers = selection.particles.first().map_or(0, |frame| frame.particles.len());
            let fraction = concentration(selection.config, squirmers, selection.planar);
            let speeds = mean_speeds::compute(selection.particles, selection.plane, fraction, selection.planar)?;
            Ok(mean_speeds::output(&speeds))
        },
    },
    Statistic {
        stat: StatName::MeanSquareDisplacement,
        name: "msd",
        requirement: |run| {
            (run.obstacles == 0 || run.obstacle_frames < 2)
                .then_some("it needs an obstacle logged in at least two frames")
        },
        reads: OBSTACLES,
        compute: |selection| Ok(msd::output(&msd::compute(selection.obstacles, &selection.periodic, selection.planar))),
    },
    Statistic {
        stat: StatName::DirectionDistribution,
        name: "p_theta",
        requirement: |run| (run.obstacles == 0).then_some("the run has no obstacle"),
        reads: OBSTACLES,
        compute: |selection| {
            let shape = first_obstacle_shape(selection)?;
            let radius = selection.config.squirmers.radius;
            let contact_gap = radius;
            Ok(p_theta::output(&p_theta::compute(
                selection.obstacles,
                selection.particles,
                0,
                &shape,
                &selection.periodic,
                radius,
                contact_gap,
            )))
        },
    },
    Statistic {
        stat: StatName::Density,
        name: "density",
        requirement: |run| (run.obstacles == 0 || run.squirmers == 0).then_some("it needs an obstacle and squirmers"),
        reads: PARTICLES_AND_OBSTACLES,
        compute: |selection| {
            let shape = first_obstacle_shape(selection)?;
            let radius = selection.config.squirmers.radius;
            let [lx, ly, _] = selection.config.domain.length;
            let half_width = (shape.in_plane_extent() + 6.0 * radius).min(0.5 * lx.min(ly));
            Ok(density::output(&density::compute(
                selection.obstacles,
                selection.particles,
                0,
                &shape,
                &selection.periodic,
                0.5 * radius,
                half_width,
            )))
        },
    },
    Statistic {
        stat: StatName::ComovingFlow,
        name: "comoving_flow",
        requirement: |run| {
            (!run.axis_plane).then_some("no logged field plane passes through the first squirmer's swimming axis")
        },
        reads: PARTICLES,
        compute: |selection| {
            let (record, swimmer) = comoving_flow::find(&selection.planes, selection.particles).ok_or_else(|| {
                ReplayError::Unavailable {
                    stat: StatName::ComovingFlow,
                    reason: "no field plane record through the first squirmer's axis in the time window".into(),
                }
            })?;
            let radius = selection.config.squirmers.radius;
            Ok(comoving_flow::output(&comoving_flow::compute(record, swimmer, &selection.periodic, radius)?))
        },
    },
    Statistic {
        stat: StatName::MonolayerFlow,
        name: "monolayer_flow",
        requirement: |run| {
            (!(run.planar && run.plane && run.squirmers > q6::NEIGHBOURS))
                .then_some("it needs a monolayer of at least seven squirmers and a field plane normal to z")
        },
        reads: PARTICLES_AND_PLANE,
        compute: |selection| {
            let radius = selection.config.squirmers.radius;
            let flow = monolayer_flow::compute(selection.plane, selection.particles, &selection.periodic, radius)?;
            Ok(monolayer_flow::output(&flow))
        },
    },
    Statistic {
        stat: StatName::VerticalFlow,
        name: "vertical_flow",
        requirement: |run| {
            (!(run.planar && run.vertical_plane)).then_some("it needs a monolayer and a field plane normal to x or y")
        },
        reads: PARTICLES,
        compute: |selection| {
            if selection.vertical.is_empty() {
                return Err(no_frames(StatName::VerticalFlow, "vertical /fields"));
            }
            let radius = selection.config.squirmers.radius;
            let monolayer = 0.5 * selection.config.domain.length[2];
            vertical_flow::snapshot(selection.vertical, selection.particles, radius, monolayer)
        },
    },
    Statistic {
        stat: StatName::SpeedDecay,
        name: "speed_decay",
        requirement: |run| {
            (!(run.planar && run.vertical_plane)).then_some("it needs a monolayer and a field plane normal to x or y")
        },
        reads: EITHER,
        compute: |selection| {
            if selection.vertical.is_empty() {
                return Err(no_frames(StatName::SpeedDecay, "vertical /fields"));
            }
            let monolayer = 0.5 * selection.config.domain.length[2];
            Ok(vertical_flow::decay_output(&vertical_flow::decay(selection.vertical, monolayer)?))
        },
    },
    Statistic {
        stat: StatName::Migration,
        name: "migration",
        requirement: |run| {
            (run.obstacles == 0 || run.obstacle_frames < 2)
                .then_some("it needs an obstacle logged in at least two frames")
        },
        reads: OBSTACLES,
        compute: |selection| {
            let id = selection.obstacles[0].obstacles.first().map_or(0, |body| body.id as usize);
            let opening_angle = match selection.config.obstacles.get(id).map(|o| &o.shape) {
                Some(ObstacleShape::Wedge(wedge)) => wedge.opening_angle,
                _ => f64::NAN,
            };
            let result = migration::compute(selection.obstacles, &selection.periodic, selection.planar, opening_angle);
            Ok(migration::output(&result))
        },
    },
];

/// The row of `stat`.
pub(super) fn statistic(stat: StatName) -> &'static Statistic {
    STATISTICS.iter().find(|row| row.stat == stat).expect("every statistic has a row")
}

pub(super) fn no_frames(stat: StatName, what: &str) -> ReplayError {
    ReplayError::Unavailable { stat, reason: format!("no {what} frames in the time window") }
}

/// Distance bins of `width` out to half the shortest box side (of the x-y plane in a monolayer).
fn distance_bins(selection: &Selection, width: f64) -> g_r::DistanceBins {
    let [lx, ly, lz] = selection.config.domain.length;
    let shortest = if selection.planar { lx.min(ly) } else { lx.min(ly).min(lz) };
    g_r::DistanceBins { width, max_distance: 0.5 * shortest, planar: selection.planar }
}
