//! Time-averaged mean speeds of Fig. 10: <mean |u|> of the in-plane fluid velocity (fluid samples
//! of the monolayer plane, outside every body) and <mean |U_p|> of the squirmers, each the time
//! mean of the spatial (or over-squirmers) mean, against the concentration: the area fraction
//! N pi a^2 / (L_x L_y) in a monolayer, else the volume fraction N 4/3 pi a^3 / (L_x L_y L_z).

use super::fields::check_plane;
use super::plot::{Figure, LinePanel, Series, SeriesStyle};
use super::table::Table;
use super::{ReplayError, StatOutput};
use crate::simulation::records::{FieldPlaneRecord, ParticlesRecord};

/// The two averages of Fig. 10.
#[derive(Debug, Clone, PartialEq)]
pub struct MeanSpeeds {
    /// Area fraction (monolayer) or volume fraction.
    pub concentration: f64,
    /// True for an area fraction.
    pub planar: bool,
    /// <mean |u|>, `NaN` without field samples.
    pub fluid: f64,
    /// <mean |U_p|>.
    pub particles: f64,
    /// Field frames averaged.
    pub fluid_frames: usize,
    /// Particle frames averaged.
    pub particle_frames: usize,
}

/// Time mean of the squirmers' mean |U_p|.
pub fn mean_particle_speed(particles: &[ParticlesRecord]) -> f64 {
    let mut total = 0.0;
    let mut frames = 0usize;
    for frame in particles.iter().filter(|f| !f.particles.is_empty()) {
        let sum: f64 = frame
            .particles
            .iter()
            .map(|p| {
                (p.velocity[0] * p.velocity[0] + p.velocity[1] * p.velocity[1] + p.velocity[2] * p.velocity[2]).sqrt()
            })
            .sum();
        total += sum / frame.particles.len() as f64;
        frames += 1;
    }
    if frames > 0 { total / frames as f64 } else { f64::NAN }
}

/// Time mean of the in-plane fluid speed averaged over fluid samples.
pub fn mean_fluid_speed(planes: &[FieldPlaneRecord]) -> Result<f64, ReplayError> {
    let (mut total, mut frames) = (0.0, 0usize);
    for record in planes {
        let plane = check_plane(record)?;
        let (mut sum, mut count) = (0.0, 0usize);
        for index in 0..plane.u.len() {
            if plane.is_fluid(index) {
                sum += (plane.u[index] * plane.u[index] + plane.v[index] * plane.v[index]).sqrt();
                count += 1;
            }
        }
        if count > 0 {
            total += sum / count as f64;
            frames += 1;
        }
    }
    Ok(if frames > 0 { total / frames as f64 } else { f64::NAN })
}

/// Both averages; `concentration` and `planar` come from the configuration.
pub fn compute(
    particles: &[ParticlesRecord],
    planes: &[FieldPlaneRecord],
    concentration: f64,
    planar: bool,
) -> Result<MeanSpeeds, ReplayError> {
    Ok(MeanSpeeds {
        concentration,
        planar,
        fluid: mean_fluid_speed(planes)?,
        particles: mean_particle_speed(particles),
        fluid_frames: planes.len(),
        particle_frames: particles.len(),
    })
}

/// One-row table and the two averages against the concentration (compared runs join into
/// curves, as in Fig. 10).
pub fn output(speeds: &MeanSpeeds) -> StatOutput {
    let fraction = if speeds.planar { "area_fraction" } else { "volume_fraction" };
    let mut table =
        Table::new(&[fraction, "mean_fluid_speed", "mean_particle_speed", "fluid_frames", "particle_frames"]);
    table.push_numbers(&[
        speeds.concentration,
        speeds.fluid,
        speeds.particles,
        speeds.fluid_frames as f64,
        speeds.particle_frames as f64,
    ]);
    let panel = LinePanel {
        title: "Time-averaged mean speeds (Fig. 10)".into(),
        x_label: if speeds.planar { "area fraction phi".into() } else { "volume fraction phi".into() },
        y_label: "mean speed".into(),
        x_log: false,
        y_log: false,
        series: vec![
            Series {
                label: "squirmers <|U_p|>".into(),
                points: vec![[speeds.concentration, speeds.particles]],
                style: SeriesStyle::LineMarkers,
            },
            Series {
                label: "fluid <|u|>".into(),
                points: vec![[speeds.concentration, speeds.fluid]],
                style: SeriesStyle::LineMarkers,
            },
        ],
        join_runs: true,
    };
    StatOutput { table, figure: Figure::Lines(vec![panel]) }
}
